"""The envelope table build and `envelope validate` on the Dask engine of netcatch.sweep (issue 12, D5).

The same small table is built by the CLI (`netcatch envelope build`), by netcatch.envelope_build in
this process (client="cxx"), through the engine serially, on a 1-worker LocalCluster made by the call
and on a 2-worker LocalCluster the test brings as a Client: the files must be the same bytes. The same
holds for a small validation's draws.csv (and summary.json but its wall time), on a boundary draw so
that the truth is neither all captured nor all missed. A failed node is a RuntimeError with nothing
written; bad input and an unreachable scheduler raise before anything runs or is written.
"""
import json
import os
import socket
import subprocess
import time
import warnings
from pathlib import Path

import pytest
import yaml

try:
    from dask import distributed as dd
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError(f"test_envelope_engine.py needs dask[distributed] ({e}); apps/bootstrap.sh installs it") from e

import netcatch

CLI = os.environ.get("NETCATCH_CLI")
# The drag-free net (data/nets/drag_free.yaml and net_drag_free.yaml's spread over the default table's
# config): what these tests check (every engine gives the same bytes) does not depend on the net, and
# its shots cost a fraction of the default net's in air. The default net's validation path runs in
# test_envelope.py and the C++ suite (EnvelopeValidation.*).
# Read from those files (the keys where drag_free.yaml differs from default.yaml), not written again here.
DATA = Path(__file__).resolve().parents[2] / "data"


def drag_free_keys():
    free, air = (yaml.safe_load((DATA / "nets" / f).read_text()) for f in ("drag_free.yaml", "default.yaml"))
    keys = {f"{sec}.{k}": v for sec in ("net", "solver") for k, v in free[sec].items() if air[sec].get(k) != v}
    keys["launch.spread_angle_deg"] = yaml.safe_load(
        (DATA / "scenarios" / "net_drag_free.yaml").read_text())["launch"]["spread_angle_deg"]
    return keys


DRAG_FREE = drag_free_keys()
# Two grid nodes (shooter_vx 0 and 3 m/s) of 0.35 s with a rim of 8 rays: every part of a node's data.
BUILD = {**DRAG_FREE, "table.shooter_vx": [0.0, 3.0], "table.shooter_vy": [0.0], "table.shooter_vz": [0.0], "table.wind_x": [0.0],
         "duration": 0.35,
         "table.rim_angles": 8}
# Four boundary draws (near the decision boundary: captures and misses) against a two-node table
# of the drag-free net with a rim and a sheet (built by the test: every outcome field of a draw
# crosses the engine, draws.csv's rim / sheet columns included; the shipped loop table is 16 MB to
# parse in every worker); the twin at the same step (half the cost of the default 0.5: ~1 s of CPU
# per draw).
DRAWS = 4
VALIDATE = {"validation.draws": DRAWS, "validation.distribution": "boundary", "validation.bootstrap": 200,
            "validation.jobs": 2, "validation.twin_step_factor": 1.0}
RIM_TABLE = {**DRAG_FREE, "table.shooter_vx": [0.0, 3.0], "table.shooter_vy": [0.0], "table.shooter_vz": [0.0], "table.wind_x": [0.0],
             "table.rim_angles": 16, "table.rim_margin": 0.05}


def sets(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={json.dumps(v) if isinstance(v, list) else v}"]
    return out


@pytest.fixture(scope="module")
def client():
    with dd.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                         host="127.0.0.1") as cluster, dd.Client(cluster) as c:
        yield c


def test_the_table_is_the_same_bytes_on_every_engine(tmp_path, client):
    paths = {}
    if CLI:
        paths["cli"] = tmp_path / "cli.json"
        r = subprocess.run([CLI, "envelope", "build", *sets(BUILD), "--out", str(paths["cli"]), "--quiet"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    tables = {}
    for name, kw in {"cxx": {}, "serial": dict(client="serial"), "one": dict(client=None, n_workers=1),
                     "two": dict(client=client, chunk=1)}.items():
        paths[name] = tmp_path / f"{name}.json"
        tables[name] = netcatch.envelope_build(overrides=BUILD, out=paths[name], progress=False, **kw)
    ref = paths["cxx"].read_bytes()
    for name, p in paths.items():
        assert p.read_bytes() == ref, name
    assert sorted(os.listdir(tmp_path)) == sorted(p.name for p in paths.values()), "no temporary files left"
    t = tables["two"]
    assert t.num_nodes == 2 and t.hash == tables["cxx"].hash
    # The nodes differ (a constant table would make the identity say nothing): the shooter's 3 m/s
    # carries the net further.
    a, b = t.track(shooter_vx=0.0), t.track(shooter_vx=3.0)
    assert b[-1].mean(axis=0)[0] > a[-1].mean(axis=0)[0] + 0.5


def test_the_draws_are_the_same_on_every_engine(tmp_path, client):
    table = tmp_path / "rim_table.json"
    netcatch.envelope_build(overrides=RIM_TABLE, out=table, progress=False)
    validate = {**VALIDATE, "validation.table": str(table)}
    outs = {}
    if CLI:
        outs["cli"] = tmp_path / "cli"
        r = subprocess.run([CLI, "envelope", "validate", *sets(validate), "--out", str(outs["cli"]), "--quiet",
                            "--no-plots"],
                           capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
        assert r.returncode == 0, r.stderr
    summaries, engines = {}, {}
    for name, kw in {"cxx": {}, "serial": dict(client="serial", chunk=3), "one": dict(client=None, n_workers=1),
                     "two": dict(client=client, chunk=1)}.items():
        outs[name] = tmp_path / name
        if name == "cxx":
            summaries[name] = netcatch.envelope_validate(overrides=validate, out=outs[name], progress=False, **kw)
            continue
        # VALIDATE sets validation.jobs: not used on the engine, which says so.
        with pytest.warns(UserWarning, match=r"validation.jobs = 2 is not used by netcatch.envelope_validate"):
            summaries[name] = netcatch.envelope_validate(overrides=validate, out=outs[name], progress=False, **kw)
        engines[name] = json.loads((outs[name] / "summary.json").read_text())["engine"]
        assert summaries[name]["engine"] == engines[name], name
    # Where the shots ran (summary.json's "engine", run metadata as wall_seconds; not on the C++ path).
    assert engines["serial"] == {"name": "serial", "workers": 1, "tasks": 2, "validation_jobs": {
        "value": 2, "used": False, "why": "the truth shots ran as the engine's tasks, one thread per worker"}}
    assert engines["one"]["name"].startswith("LocalCluster(1") and engines["one"]["workers"] == 1
    assert engines["two"]["workers"] == 2 and engines["two"]["tasks"] == DRAWS
    assert all(e["validation_jobs"]["used"] is False for e in engines.values())
    assert "engine" not in summaries["cxx"] and "engine" not in json.loads((outs["cxx"] / "summary.json").read_text())

    def summary(d):
        s = json.loads((d / "summary.json").read_text())
        s.pop("wall_seconds")
        s.pop("engine", None)
        return s

    ref_draws = (outs["cxx"] / "draws.csv").read_bytes()
    ref = summary(outs["cxx"])
    for name, d in outs.items():
        assert (d / "draws.csv").read_bytes() == ref_draws, name
        assert (d / "corners_S.csv").read_bytes() == (outs["cxx"] / "corners_S.csv").read_bytes(), name
        assert (d / "config.resolved.yaml").read_bytes() == (outs["cxx"] / "config.resolved.yaml").read_bytes(), name
        assert summary(d) == ref, name
    for name, s in summaries.items():
        s = dict(s)
        s.pop("wall_seconds")
        s.pop("engine", None)
        assert s == ref, name
    lines = ref_draws.decode().splitlines()
    col = lines[0].split(",").index("truth")
    truth = [line.split(",")[col] for line in lines[1:]]
    assert len(truth) == DRAWS
    assert len(set(truth)) > 1, f"the truth is constant ({truth}): choose draws with captures and misses"
    # The rim / sheet columns came through (the loop table stores both): no nan where a crossing exists.
    head = lines[0].split(",")
    rows = [dict(zip(head, line.split(","))) for line in lines[1:]]
    crossed = [r for r in rows if float(r["rim_cross_time"]) >= 0]
    assert crossed, "no draw with a crossing: the rim / sheet columns are untested"
    for r in crossed:
        for c in ("rim_rho", "rim_radius", "sheet_radius", "fire_rim", "fire_sheet", "t_open", "t_close"):
            assert r[c] != "nan", (c, r)
    assert "sheet" in ref["variants"] and "sheet_margin_scan" in ref
    assert ref["truth_floor"]["n"] == DRAWS


def test_validation_jobs_is_warned_about_only_when_the_caller_set_it(tmp_path):
    # One box draw (a miss: cheap); the shipped envelope_validate.yaml sets validation.jobs: 2, which is
    # no request of the caller's: no warning, but summary.json still says the value was not used.
    one = {"validation.draws": 1, "validation.twin": False, "validation.bootstrap": 50}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = netcatch.envelope_validate(overrides=one, client="serial", progress=False)
    assert s["engine"]["validation_jobs"] == {"value": 2, "used": False, "why": "the truth shots ran as the "
                                              "engine's tasks, one thread per worker"}
    as_dict = {"validation": {"jobs": 1, "draws": 1, "twin": False, "bootstrap": 50}}  # a config dict
    for cfg, ov in ((as_dict, None), (None, {**one, "validation.jobs": 1})):
        with pytest.warns(UserWarning, match=r"validation.jobs = 1 is not used .*client='serial'"):
            s = netcatch.envelope_validate(cfg, ov, client="serial", progress=False)
        assert s["engine"]["validation_jobs"]["value"] == 1


def test_a_failed_node_raises_and_writes_nothing(tmp_path, client):
    # A wall-time limit of 1 ns ends every shot with status timeout: EnvelopeTable::BuildNode throws.
    for kw in (dict(client="serial"), dict(client=client)):
        out = tmp_path / "t.json"
        with pytest.raises(RuntimeError, match=r"the shot at node [01] ended with timeout"):
            netcatch.envelope_build(overrides={**BUILD, "solver.timeout": 1e-9}, out=out, progress=False, **kw)
        assert list(tmp_path.iterdir()) == []
    # Node data that does not fit the grid is refused when assembled.
    plan = netcatch.EnvelopeBuildPlan(overrides=BUILD)
    with pytest.raises(ValueError, match="0 nodes given, the grid has 2"):
        plan.assemble([])
    node = plan.node(0)
    with pytest.raises(ValueError, match="node 1 holds"):
        plan.assemble([node, (node[0][:-12], *node[1:])])


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_a_clear_error_and_nothing_is_written(tmp_path):
    addr = f"tcp://127.0.0.1:{free_port()}"
    for fn, kw in ((netcatch.envelope_build, dict(overrides=BUILD, out=tmp_path / "t.json")),
                   (netcatch.envelope_validate, dict(overrides=VALIDATE, out=tmp_path / "v"))):
        t0 = time.perf_counter()
        with pytest.raises(ConnectionError, match="could not reach the Dask scheduler at " + addr):
            fn(client=addr, timeout=2, progress=False, **kw)
        assert time.perf_counter() - t0 < 60  # bounded by the timeout (generous: a loaded machine)
        assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fn, kw, key", [
    (netcatch.envelope_build, dict(overrides={"table.shooter_vx": [2.0, 0.0]}), "table.shooter_vx"),
    (netcatch.envelope_build, dict(overrides={"table.shooter_vxx": [0.0]}), "table.shooter_vxx"),
    (netcatch.envelope_build, dict(overrides=BUILD, n_workers=0), "n_workers"),
    (netcatch.envelope_build, dict(overrides=BUILD, timeout=0), "timeout"),
    (netcatch.envelope_build, dict(overrides=BUILD, chunk=0), "chunk"),
    (netcatch.envelope_validate, dict(overrides={"validation.draws": 0}), "validation.draws"),
    (netcatch.envelope_validate, dict(overrides={"validation.table": "no/such.json"}), "validation.table"),
    (netcatch.envelope_validate, dict(overrides=VALIDATE, chunk=0), "chunk"),
    (netcatch.envelope_validate, dict(overrides=VALIDATE, start_method="thread"), "start_method"),
])
def test_bad_input_names_the_key_and_writes_nothing(tmp_path, fn, kw, key):
    out = tmp_path / ("t.json" if fn is netcatch.envelope_build else "v")
    with pytest.raises(netcatch.ConfigError) as e:
        fn(out=out, client="serial", progress=False, **kw)
    assert e.value.key == key, str(e.value)
    assert list(tmp_path.iterdir()) == []


def test_out_of_the_wrong_kind_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "other.txt").write_text("x")
    with pytest.raises(netcatch.ConfigError, match="^out: .* is a folder, expected a file"):
        netcatch.envelope_build(overrides=BUILD, out=tmp_path / "d", client="serial")
    with pytest.raises(netcatch.ConfigError, match="^out: .* is a file"):
        netcatch.envelope_validate(overrides=VALIDATE, out=tmp_path / "f", client="serial")
    with pytest.raises(netcatch.ConfigError, match="^out: .* not a validation's"):
        netcatch.envelope_validate(overrides=VALIDATE, out=tmp_path / "d", client="serial")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f"]
