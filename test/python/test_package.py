"""The pure-Python package (issue 12): netcatch.load_run / load_batch / load_shot (deliverable 2), the
tables checked against the files the CLI wrote, parsed independently with the csv / json modules; and
netcatch.plots (deliverable 3), each figure's lines checked against the tables they draw.

One short `netcatch run`, a 2-trial `netcatch batch` (same seed and scenario) and one
`netcatch shoot` / `netcatch net` per session; the folders are copied and damaged for the loader's
other code paths (CSV only, NPZ only, missing files, wrong kind of folder).
"""
import csv
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

# pandas and matplotlib are needed here (apps/bootstrap.sh installs them): a missing one fails the
# test run with this message rather than skipping the package tests silently.
try:
    import pandas  # noqa: F401
    import matplotlib  # noqa: F401
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError(f"test_package.py needs pandas and matplotlib ({e}); apps/bootstrap.sh installs them "
                      "(python3 -m pip install pandas matplotlib)") from e

import netcatch
from netcatch import tables as nt

CLI = os.environ.get("NETCATCH_CLI")
needs_cli = pytest.mark.skipif(not CLI, reason="NETCATCH_CLI not set (the netcatch program was not built)")
pytestmark = needs_cli

SEED = 7
SHORT = ["--set", "duration=8", "--set", 'modes.commands=["0 search", "1 surround", "4 capture"]']


def cli(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"netcatch {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("outputs")


@pytest.fixture(scope="session")
def run_dir(out):
    d = out / "run"
    cli("run", "paper_sim", *SHORT, "--seed", SEED, "--out", d, "--no-plots", "--quiet")
    return d


@pytest.fixture(scope="session")
def batch_dir(out):
    d = out / "batch"
    cli("batch", "paper_sim", *SHORT, "--seed", SEED, "--trials", 2, "--jobs", 1, "--out", d, "--quiet")
    return d


@pytest.fixture(scope="session")
def shoot_dir(out):
    d = out / "shoot"
    cli("shoot", "--set", "target.position=[8.0, 0.02, -0.79]", "--set", "capture.stop_at_verdict=true",
        "--out", d, "--quiet")
    return d


@pytest.fixture(scope="session")
def net_dir(out):
    d = out / "net"
    cli("net", "--set", "net.nodes_per_side=8", "--set", "duration=0.05", "--set", "solver.method=explicit",
        "--out", d, "--quiet")
    return d


def read_csv(path):
    """(header, rows of str) with the csv module: the independent parse."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_table_equals_csv(df, path):
    header, rows = read_csv(path)
    assert list(df.columns) == header, path
    assert len(df) == len(rows) and len(rows) > 0, path
    for j, col in enumerate(header):
        got = df[col].to_numpy()
        if got.dtype.kind in "OU":  # text columns
            assert [str(v) for v in got] == [r[j] for r in rows], (path, col)
        else:
            want = np.array([float(r[j]) for r in rows])
            # Exact: both are the float64 the C++ printed with 17 digits (NaN where it printed nan).
            np.testing.assert_array_equal(got.astype(float), want, err_msg=f"{path}: column {col}")


# ---------------------------------------------------------------------------------------------
# load_run


def test_run_tables_equal_the_csv_files(run_dir):
    run = netcatch.load_run(run_dir)
    assert (run_dir / "log.npz").is_file()  # the default run writes both; the tables come from the NPZ
    for name in nt.RUN_TABLES + ("events",):
        assert_table_equals_csv(getattr(run, name), run_dir / f"{name}.csv")
    # Pursuers: 4 of them, one row each per control step.
    p = run.pursuers
    assert sorted(p["pursuer"].unique()) == [0, 1, 2, 3]
    assert len(p) == 4 * len(run.target)


def test_run_seed_config_summary(run_dir):
    run = netcatch.load_run(run_dir)
    assert run.seed == int((run_dir / "seed.txt").read_text()) == SEED
    assert run.summary == json.loads((run_dir / "summary.json").read_text())
    assert run.summary["seed"] == SEED
    assert run.config == yaml.safe_load((run_dir / "config.resolved.yaml").read_text())
    # The overrides given on the command line are in the resolved config.
    assert run.config["duration"] == 8.0 and run.config["seed"] == SEED
    assert run.config["modes"]["commands"] == ["0 search", "1 surround", "4 capture"]
    assert run.timing is not None and run.timing["wall_seconds"] > 0


def test_run_shots_and_types(run_dir):
    run = netcatch.load_run(run_dir)
    shots = run.summary["shots"]
    assert len(run.shots) == len(shots) == run.summary["shots_fired"]
    assert len(shots) > 0, "the capture-mode run should fire (the shots table would be untested)"
    for row, s in zip(run.shots.itertuples(), shots):
        assert (row.shooter, row.t_fire, row.verdict) == (s["shooter"], s["t_fire"], s["verdict"])
        assert [row.true_x, row.true_y, row.true_z] == s["truth_in_shooter_frame"]
        assert (math.isnan(row.t_contact) if s["t_contact"] is None else row.t_contact == s["t_contact"])
    fires = run.events[run.events["kind"] == "fire"]
    assert len(fires) == len(shots)
    assert run.pursuers["pursuer"].dtype == np.int64 and run.pursuers["mode"].dtype == np.int64
    assert run.pursuers["armed"].dtype == bool and run.estimates["initialised"].dtype == bool
    assert run.pursuers["mode"].between(0, len(nt.MODE_NAMES) - 1).all()
    assert run.pursuers["px"].dtype == np.float64
    # Every column the C++ writes has a documented unit (a new column without one fails here).
    for name, df in run.tables.items():
        assert "?" not in df.attrs["units"].values(), (name, df.attrs["units"])
        assert set(df.columns) <= set(nt.UNITS[name]), name


def test_run_from_csv_only_and_npz_only(run_dir, tmp_path):
    ref = netcatch.load_run(run_dir)
    csv_only = tmp_path / "csv_only"
    shutil.copytree(run_dir, csv_only)
    (csv_only / "log.npz").unlink()
    npz_only = tmp_path / "npz_only"
    shutil.copytree(run_dir, npz_only)
    for name in nt.RUN_TABLES:
        (npz_only / f"{name}.csv").unlink()
    a, b = netcatch.load_run(csv_only), netcatch.load_run(npz_only)
    assert b.target.attrs["source"].endswith("log.npz") and a.target.attrs["source"].endswith("target.csv")
    for name in nt.RUN_TABLES:
        for other in (a, b):
            got, want = other.tables[name], ref.tables[name]
            assert list(got.columns) == list(want.columns) and (got.dtypes == want.dtypes).all(), name
            np.testing.assert_array_equal(got.to_numpy(float), want.to_numpy(float), err_msg=name)


# ---------------------------------------------------------------------------------------------
# load_batch


def test_batch_trials_equal_the_summary(batch_dir, run_dir):
    b = netcatch.load_batch(batch_dir)
    s = json.loads((batch_dir / "summary.json").read_text())
    assert b.summary == s and b.seed == int((batch_dir / "seed.txt").read_text()) == SEED
    assert b.config == yaml.safe_load((batch_dir / "config.resolved.yaml").read_text())
    assert len(b.trials) == s["trials"] == 2
    assert list(b.trials["trial"]) == [0, 1] and list(b.trials["seed"]) == [SEED, SEED + 1]
    for row, want in zip(b.trials.to_dict("records"), s["per_trial"]):
        for k, v in want.items():
            assert (math.isnan(row[k]) if v is None else row[k] == v), (k, row[k], v)
    assert b.capture_rate == s["capture_rate"]
    # Trial 0 of the batch is the run of the same seed and scenario (the same loop, without logs).
    run = netcatch.load_run(run_dir)
    t0 = b.trials.iloc[0]
    assert t0["verdict"] == run.summary["verdict"] and t0["shots_fired"] == run.summary["shots_fired"]
    assert t0["min_separation"] == run.summary["min_separation"]


# ---------------------------------------------------------------------------------------------
# load_shot


def test_shoot_folder(shoot_dir):
    shot = netcatch.load_shot(shoot_dir)
    stats = json.loads((shoot_dir / "stats.json").read_text())
    assert shot.kind == "shoot" and shot.stats == stats and shot.seed == stats["seed"]
    assert shot.config == yaml.safe_load((shoot_dir / "config.resolved.yaml").read_text())
    assert shot.config["target"]["position"] == [8.0, 0.02, -0.79]
    assert shot.verdict == json.loads((shoot_dir / "verdict.json").read_text()) == stats["verdict"]
    assert_table_equals_csv(shot.corners, shoot_dir / "corners.csv")
    assert_table_equals_csv(shot.target, shoot_dir / "target.csv")
    assert_table_equals_csv(shot.contacts, shoot_dir / "contacts.csv")
    assert shot.contacts["num_contacts"].dtype == np.int64
    check_nodes(shot, stats)


def test_net_folder(net_dir):
    shot = netcatch.load_shot(net_dir)
    stats = json.loads((net_dir / "stats.json").read_text())
    assert shot.kind == "net" and shot.target is None and shot.contacts is None and shot.verdict is None
    assert shot.config["net"]["nodes_per_side"] == 8 and stats["num_nodes"] == 8 * 8 + 4
    assert_table_equals_csv(shot.corners, net_dir / "corners.csv")
    check_nodes(shot, stats)


def check_nodes(shot, stats):
    """Axis order (time, node, xyz): each corner column of corners.csv is one node's coordinate."""
    T, N = len(shot.corners), stats["num_nodes"]
    assert shot.positions.shape == (T, N, 3) and shot.t.shape == (T,)
    np.testing.assert_array_equal(shot.t, shot.corners["t"].to_numpy())
    assert shot.masses.shape == (N,) and shot.threads.shape == (stats["num_threads"], 2)
    assert shot.masses.sum() == pytest.approx(stats["total_mass_kg"], rel=1e-12)
    assert shot.threads.min() >= 0 and shot.threads.max() < N
    found = []
    for c in range(4):
        xyz = shot.corners[[f"c{c}_x", f"c{c}_y", f"c{c}_z"]].to_numpy()  # (T, 3)
        match = [k for k in range(N) if np.array_equal(shot.positions[:, k, :], xyz)]
        assert len(match) == 1, (c, match)
        found += match
    assert len(set(found)) == 4


# ---------------------------------------------------------------------------------------------
# Errors and load()


def test_load_dispatches_on_the_folder(run_dir, batch_dir, shoot_dir):
    assert isinstance(netcatch.load(run_dir), nt.Run)
    assert isinstance(netcatch.load(batch_dir), nt.Batch)
    assert isinstance(netcatch.load(shoot_dir), nt.Shot)


def test_errors_name_the_folder_and_what_was_expected(run_dir, batch_dir, shoot_dir, tmp_path):
    missing = tmp_path / "nothing_here"
    with pytest.raises(FileNotFoundError, match="nothing_here.*no such folder"):
        netcatch.load_run(missing)
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("x")
    with pytest.raises(ValueError, match="a_file.txt.*is a file"):
        netcatch.load_shot(a_file)
    empty = tmp_path / "empty"
    empty.mkdir()
    for loader, expected in ((netcatch.load_run, "summary.json with shots"),
                             (netcatch.load_batch, "per_trial"),
                             (netcatch.load_shot, "stats.json, corners.csv"),
                             (netcatch.load, "not a netcatch output folder")):
        with pytest.raises(ValueError, match="empty") as e:
            loader(empty)
        assert expected in str(e.value)
    with pytest.raises(ValueError, match="batch.*use netcatch.load_batch"):
        netcatch.load_run(batch_dir)
    with pytest.raises(ValueError, match="run.*use netcatch.load_run"):
        netcatch.load_batch(run_dir)
    with pytest.raises(ValueError, match="use netcatch.load_run"):
        netcatch.load_shot(run_dir)
    with pytest.raises(ValueError, match="use netcatch.load_shot"):
        netcatch.load_run(shoot_dir)
    # A run folder with a file missing: FileNotFoundError naming the file.
    broken = tmp_path / "broken"
    shutil.copytree(run_dir, broken)
    (broken / "events.csv").unlink()
    with pytest.raises(FileNotFoundError, match="events.csv"):
        netcatch.load_run(broken)
    (broken / "events.csv").write_text("t,pursuer,kind,detail\n")
    (broken / "seed.txt").write_text("seven\n")
    with pytest.raises(ValueError, match="seed.txt.*'seven' is not an integer"):
        netcatch.load_run(broken)
    no_tables = tmp_path / "no_tables"
    shutil.copytree(run_dir, no_tables)
    (no_tables / "log.npz").unlink()
    (no_tables / "pursuers.csv").unlink()
    with pytest.raises(FileNotFoundError, match="no pursuers table"):
        netcatch.load_run(no_tables)


def test_import_needs_neither_pandas_nor_matplotlib():
    """`import netcatch` loads the compiled core only; the loaders are attributes loaded on use."""
    code = ("import sys, netcatch; assert 'pandas' not in sys.modules and 'matplotlib' not in sys.modules, "
            "sorted(m for m in sys.modules if m.split('.')[0] in ('pandas', 'matplotlib')); "
            "assert netcatch.run is netcatch._core.run; assert callable(netcatch.load_run)")
    r = subprocess.run([os.sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


# ---------------------------------------------------------------------------------------------
# netcatch.plots: the figures hold the data of the folder (checked line by line against the tables)


def _png_ok(fig, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=40)
    assert path.stat().st_size > 1000 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fig5_panels_hold_the_run(run_dir, tmp_path):
    from matplotlib.figure import Figure

    run = netcatch.load_run(run_dir)
    fig = netcatch.plots.fig5(run_dir)  # a folder works as well as a Run
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    a, b, c, d = fig.axes
    assert a.name == "3d" and "(a)" in a.get_title() and "(d)" in d.get_title()
    P, E = run.pursuers, run.estimates
    # (b) one line per pursuer: its gimbal error in degrees against t.
    assert len(b.lines) == 4
    for i, line in enumerate(b.lines):
        m = P["pursuer"] == i
        np.testing.assert_array_equal(line.get_xdata(), P["t"][m].to_numpy())
        np.testing.assert_allclose(line.get_ydata(), np.degrees(P["gimbal_error"][m].to_numpy()), rtol=1e-15)
    # (c) position and velocity error of estimator 0 per pursuer, initialised rows only.
    assert len(c.lines) == 8 and run.summary["estimators"][0] in c.get_title()
    for i in range(4):
        m = (E["estimator"] == 0) & (E["pursuer"] == i) & E["initialised"]
        assert m.sum() > 0
        np.testing.assert_array_equal(c.lines[2 * i].get_ydata(), E["err_p"][m].to_numpy())
        np.testing.assert_array_equal(c.lines[2 * i + 1].get_ydata(), E["err_v"][m].to_numpy())
    # (d) one red star per shot fired, at its fire time.
    stars = [ln for ln in d.lines if ln.get_marker() == "*"]
    assert sorted(float(s.get_xdata()[0]) for s in stars) == sorted(run.shots["t_fire"])
    assert run.summary["verdict"] in d.get_title()
    # (a) the true target path.
    np.testing.assert_array_equal(a.lines[4].get_data_3d()[0], run.target["px"].to_numpy())
    _png_ok(fig, tmp_path / "fig5.png")
    with pytest.raises(ValueError, match="estimator=9"):
        netcatch.plots.fig5(run, estimator=9)


def test_net_opening_is_the_corner_diagonals(shoot_dir, tmp_path):
    fig = netcatch.plots.net_opening(shoot_dir)
    ax = fig.axes[0]
    header, rows = read_csv(shoot_dir / "corners.csv")  # independent: csv module, plain arithmetic
    col = {h: j for j, h in enumerate(header)}

    def diag(a, b):
        return [math.dist([float(r[col[f"c{a}_{x}"]]) for x in "xyz"], [float(r[col[f"c{b}_{x}"]]) for x in "xyz"])
                for r in rows]

    np.testing.assert_allclose(ax.lines[0].get_ydata(), diag(0, 2), rtol=1e-14)
    np.testing.assert_allclose(ax.lines[1].get_ydata(), diag(1, 3), rtol=1e-14)
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), [float(r[0]) for r in rows])
    tc = json.loads((shoot_dir / "verdict.json").read_text()).get("first_contact_time")
    if tc is not None and tc >= 0:  # the contact line
        assert any(np.array_equal(np.asarray(ln.get_xdata()), [tc, tc]) for ln in ax.lines[2:])
    _png_ok(fig, tmp_path / "opening.png")


def test_net_snapshots_draw_every_thread(net_dir, tmp_path):
    from matplotlib.collections import LineCollection

    shot = netcatch.load_shot(net_dir)
    fig = netcatch.plots.net_snapshots(shot, times=(0.0, 0.02, 0.05))
    side, front = fig.axes
    cols = [c for c in side.collections if isinstance(c, LineCollection)]
    assert len(cols) == 3  # one per snapshot
    for coll, want_t in zip(cols, (0.0, 0.02, 0.05)):
        k = int(np.argmin(np.abs(shot.t - want_t)))
        segs = np.asarray(coll.get_segments())
        assert segs.shape == (len(shot.threads), 2, 2)
        p = shot.positions[k]
        np.testing.assert_array_equal(segs[:, 0], p[shot.threads[:, 0]][:, [0, 2]])
        np.testing.assert_array_equal(segs[:, 1], p[shot.threads[:, 1]][:, [0, 2]])
    _png_ok(fig, tmp_path / "snapshots.png")
    with pytest.raises(ValueError, match="none within"):
        netcatch.plots.net_snapshots(shot, times=(5.0,))


def test_envelope_slice_draws_the_slice_of_the_draw(out, tmp_path):
    d = out / "envelope_validate"
    cli("envelope", "validate", "--set", "validation.draws=16", "--set", "validation.jobs=2", "--out", d, "--quiet",
        "--no-plots")  # (the picture under test is netcatch.plots'; the CLI's own is test_robust_cli's)
    header, rows = read_csv(d / "draws.csv")  # independent: csv module
    col = {h: j for j, h in enumerate(header)}
    sl = [r for r in rows if abs(float(r[col["y_S"]])) < 0.5]
    fig = netcatch.plots.envelope_slice(d)
    left, right = fig.axes
    # Left: one scatter per verdict (missed, grazed, captured), the slice's points by their truth.
    for k, coll in enumerate(left.collections[:3]):
        want = [(float(r[col["x_S"]]), float(r[col["z_S"]])) for r in sl if int(float(r[col["truth"]])) == k]
        np.testing.assert_array_equal(np.asarray(coll.get_offsets()).reshape(-1, 2), np.asarray(want).reshape(-1, 2))
    assert len(left.lines) == 4  # the corner tracks
    # Right: one scatter per envelope variant (the fire_* columns), the slice's points it fired at.
    variants = [h for h in header if h.startswith("fire_")]
    for name, coll in zip(variants, right.collections):
        n = sum(1 for r in sl if float(r[col[name]]) > 0)
        assert len(coll.get_offsets()) == n, name
    _png_ok(fig, tmp_path / "envelope.png")
    with pytest.raises(FileNotFoundError, match="draws.csv"):
        netcatch.plots.envelope_slice(tmp_path)


def test_plots_are_headless():
    """netcatch.plots builds Figures without pyplot (nothing shown, no global figure state)."""
    code = ("import sys, netcatch; netcatch.plots; assert 'matplotlib.pyplot' not in sys.modules")
    r = subprocess.run([os.sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
