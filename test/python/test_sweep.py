"""netcatch.sweep on Dask distributed (issue 12 deliverable 5).

The same small sweep (4 grid points x 3 trials of a shortened paper_field with the envelope scorer)
runs serially in this process, on a 1-worker LocalCluster made by sweep() and on a 2-worker
LocalCluster the test brings as a Client, with different task sizes: the tables must be identical.
A grid point's rows must be `netcatch.batch` at that point's values with the same seed, and its
Wilson interval the one batch computes. Failing trials are rows; bad input raises before anything
runs or is written.
"""
import math
import socket
import sys
import warnings

import numpy as np
import pytest

try:
    import pandas as pd
    from dask import distributed as dd
    import pyarrow  # noqa: F401
    import tqdm  # noqa: F401
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError(f"test_sweep.py needs pandas, dask[distributed], pyarrow and tqdm ({e}); apps/bootstrap.sh "
                      "installs them") from e

import netcatch
from netcatch import sweeps

SCEN = "paper_field"
BASE = {"duration": 18.0, "scorer.kind": "envelope"}
GRID = {"target.speed": [2.0, 4.0], "sensing.noise_sigma": [0.01, 0.03]}
TRIALS = 3
SEED = 1000


def small_sweep(**kw):
    return netcatch.sweep(SCEN, grid=GRID, trials=TRIALS, seed=SEED, overrides=BASE, progress=False, **kw)


@pytest.fixture(scope="module")
def serial():
    return small_sweep(client="serial", chunk=2)


def test_the_tables_do_not_depend_on_the_scheduler_or_the_workers(serial):
    # sweep() makes (and closes) a 1-worker LocalCluster; spawned workers here (fresh interpreters),
    # forked ones (the default on Linux) in the README and study tests.
    one = small_sweep(n_workers=1, chunk=3, start_method="spawn")
    with dd.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                         host="127.0.0.1") as cluster, dd.Client(cluster) as client:
        two = small_sweep(client=client, chunk=1)
        assert len(client.scheduler_info()["workers"]) == 2
    assert serial.timing["engine"] == "serial"
    assert one.timing["engine"].startswith("LocalCluster(1") and one.timing["tasks"] == 4
    assert one.timing["start_method"] == "spawn"
    assert two.timing["n_workers"] == 2 and two.timing["tasks"] == 12
    assert two.timing["processes"] == 2, "both workers ran tasks"
    for other in (one, two):
        pd.testing.assert_frame_equal(serial.trials, other.trials, check_exact=True)
        pd.testing.assert_frame_equal(serial.points, other.points, check_exact=True)
    t = serial.trials
    assert len(t) == 4 * TRIALS and list(t["point"]) == sorted(t["point"])
    assert (t["status"] == "complete").all()
    # Not a constant table: the trials differ (seeds, outcomes), so identity means something.
    assert t["seed"].tolist() == [SEED + i for i in range(TRIALS)] * 4
    assert t["min_separation"].nunique() == len(t)
    assert t["shots_fired"].sum() > 0


def test_a_grid_point_is_netcatch_batch_at_its_values(serial):
    pts = serial.points
    assert list(pts.columns[:3]) == ["point", "target.speed", "sensing.noise_sigma"]
    assert [tuple(r) for r in pts[["target.speed", "sensing.noise_sigma"]].itertuples(index=False)] == [
        (2.0, 0.01), (2.0, 0.03), (4.0, 0.01), (4.0, 0.03)]
    for p in (0, 3):
        row = pts.iloc[p]
        values = {"target.speed": row["target.speed"], "sensing.noise_sigma": row["sensing.noise_sigma"]}
        b = netcatch.batch(SCEN, {**BASE, **values}, trials=TRIALS, seed=SEED)
        mine = serial.trials[serial.trials["point"] == p].reset_index(drop=True)
        for i, ref in enumerate(b["per_trial"]):
            got = mine.iloc[i]
            assert (got["trial"], got["seed"], got["status"], got["verdict"], got["shots_fired"]) == (
                ref["trial"], ref["seed"], ref["status"], ref["verdict"], ref["shots_fired"])
            for c in ("t_capture", "t_first_fire", "min_separation", "mean_position_error"):
                want = math.nan if ref[c] is None else ref[c]
                assert got[c] == want or (math.isnan(got[c]) and math.isnan(want)), c
        assert (row["captures"], row["valid"], row["failed"]) == (b["captures"], b["valid_trials"], b["failed_trials"])
        assert row["capture_rate"] == b["capture_rate"]
        assert row["ci_low"] == pytest.approx(b["ci_low"], abs=1e-15)
        assert row["ci_high"] == pytest.approx(b["ci_high"], abs=1e-15)
    assert serial.points.attrs["ci_method"].startswith("Wilson")


def test_wilson_interval():
    assert sweeps.wilson(0, 0) == (0.0, 1.0)
    lo, hi = sweeps.wilson(11, 17)  # the paper's field result, 11 of 17
    assert lo < 11 / 17 < hi and 0.41 < lo < 0.42 and 0.82 < hi < 0.83  # [0.413, 0.827]
    lo, hi = sweeps.wilson(5, 5)  # all successes: lo = n / (n + z^2)
    assert hi == 1.0 and 0.56 < lo < 0.57


def test_failing_trials_are_rows_and_the_sweep_goes_on():
    # estimation.method: python without an estimator object fails every trial of that point when the
    # run is built (status error from the C++ batch); a net scenario that does not exist fails the
    # envelope build of its point (status task_error, every trial of the point).
    r = netcatch.sweep(SCEN, grid={"estimation.method": ["plkf", "python"]}, trials=2, seed=SEED,
                       overrides={**BASE, "duration": 2.0}, client="serial", progress=False)
    t = r.trials
    assert list(t["status"]) == ["complete", "complete", "error", "error"]
    assert t["message"].iloc[2] and "python" in t["message"].iloc[2]
    p = r.points
    assert list(p["valid"]) == [2, 0] and list(p["failed"]) == [0, 2]
    assert math.isnan(p["capture_rate"].iloc[1]) and (p["ci_low"].iloc[1], p["ci_high"].iloc[1]) == (0.0, 1.0)
    r = netcatch.sweep(SCEN, grid={"fire.table": ["none"], "fire.net_scenario": ["scenarios/net_default.yaml",
                                                                                  "scenarios/no_such_net.yaml"]},
                       trials=2, seed=SEED, overrides={"duration": 2.0}, client="serial", progress=False)
    assert list(r.trials["status"]) == ["complete", "complete", "task_error", "task_error"]
    assert "no_such_net" in r.trials["message"].iloc[3]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("kw, key", [
    (dict(grid={"target.sped": [1.0]}), "target.sped"),
    (dict(grid={"target.speed": [-1.0]}), "target.speed"),
    (dict(grid={}), "grid"),
    (dict(grid={"target.speed": []}), "grid.target.speed"),
    (dict(grid={"target.speed": 4.0}), "grid.target.speed"),
    (dict(grid={"seed": [1, 2]}), "grid.seed"),
    (dict(grid={"target.speed": [4.0]}, trials=0), "trials"),
    (dict(grid={"target.speed": [4.0]}, trials=2.5), "trials"),
    (dict(grid={"target.speed": [4.0]}, chunk=0), "chunk"),
    (dict(grid={"target.speed": [4.0]}, n_workers=0), "n_workers"),
    (dict(grid={"target.speed": [4.0]}, start_method="thread"), "start_method"),
    (dict(grid={"target.speed": [4.0]}, timeout=0), "timeout"),
])
def test_bad_input_names_the_key_and_writes_nothing(tmp_path, kw, key):
    out = tmp_path / "sweep"
    kw = {"trials": 1, **kw}
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.sweep(SCEN, seed=SEED, out=out, client="serial", progress=False, **kw)
    assert e.value.key == key, str(e.value)
    assert str(e.value).startswith(key + ": ")
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_an_unreachable_scheduler_is_a_clear_error_and_nothing_is_written(tmp_path):
    out = tmp_path / "sweep"
    address = f"tcp://127.0.0.1:{free_port()}"
    with pytest.raises(ConnectionError) as e:
        netcatch.sweep(SCEN, grid={"target.speed": [4.0]}, trials=1, out=out, client=address, timeout=1.5,
                       progress=False)
    assert address in str(e.value) and "within 1.5 s" in str(e.value)
    assert list(tmp_path.iterdir()) == []


def test_out_is_parquet_written_whole(tmp_path, capsys):
    out = tmp_path / "s"
    grid = {"target.speed": np.array([3.0, 5.0])}
    r = netcatch.sweep(SCEN, grid=grid, trials=2, seed=SEED, overrides={"duration": 2.0}, out=out,
                       client="serial", progress=True)
    err = capsys.readouterr().err
    assert "netcatch.sweep" in err and "4/4" in err  # the tqdm bar reached the end
    assert sorted(x.name for x in out.iterdir()) == ["points.parquet", "sweep.json", "timing.json",
                                                     "trials.parquet"]
    back = netcatch.load_sweep(out)
    pd.testing.assert_frame_equal(back.trials, r.trials)
    pd.testing.assert_frame_equal(back.points, r.points)
    assert back.grid == {"target.speed": [3.0, 5.0]} and back.seed == SEED
    assert back.trials.attrs["units"]["t_capture"] == "s"
    # A second sweep into the same folder replaces it whole; nothing partial is left beside it.
    r2 = netcatch.sweep(SCEN, grid={"target.speed": [4.0]}, trials=1, seed=SEED, overrides={"duration": 2.0},
                        out=out, client="serial", progress=False)
    assert len(netcatch.load_sweep(out).trials) == 1 == len(r2.trials)
    assert [x.name for x in tmp_path.iterdir()] == ["s"]  # no DIR.incomplete-* left
    # A folder that is not a sweep's is refused.
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("x")
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.sweep(SCEN, grid={"target.speed": [4.0]}, trials=1, out=other, client="serial", progress=False)
    assert e.value.key == "out"
    assert [x.name for x in other.iterdir()] == ["keep.txt"]


def test_the_heat_map_draws_the_points_table(serial):
    fig = netcatch.plots.sweep_heatmap(serial)  # x: target.speed, y: sensing.noise_sigma
    rate_ax, width_ax = fig.axes[0], fig.axes[1]  # (then the two colour bars)
    rate, width = rate_ax.images[0].get_array(), width_ax.images[0].get_array()
    texts = [t.get_text() for t in rate_ax.texts]
    assert rate.shape == (2, 2) and len(texts) == 4
    for _, r in serial.points.iterrows():
        i = GRID["sensing.noise_sigma"].index(r["sensing.noise_sigma"])
        j = GRID["target.speed"].index(r["target.speed"])
        assert rate[i, j] == r["capture_rate"] and width[i, j] == r["ci_high"] - r["ci_low"]
        assert texts[2 * i + j] == (f"{r['capture_rate']:.2f}\n[{r['ci_low']:.2f}, {r['ci_high']:.2f}]\n"
                                    f"{int(r['captures'])}/{int(r['valid'])}")
    # One key, the other fixed: rates with their interval bars.
    fig = netcatch.plots.sweep_heatmap(serial, where={"sensing.noise_sigma": 0.03})
    line = fig.axes[0].lines[0]
    want = serial.points[serial.points["sensing.noise_sigma"] == 0.03]["capture_rate"].to_numpy()
    assert np.array_equal(line.get_ydata(), want)
    with pytest.raises(ValueError, match="no_such"):
        netcatch.plots.sweep_heatmap(serial, x="no_such")
    with pytest.raises(ValueError, match="0.5 is not one of"):
        netcatch.plots.sweep_heatmap(serial, where={"sensing.noise_sigma": 0.5})


class Frozen:
    """A Python estimator that keeps its initial estimate (module level: it pickles by reference)."""

    def __init__(self, pursuer):
        self.xP = None

    def initialise(self, x0, P0):
        self.xP = (x0, P0)
        return self.xP

    def predict(self, dt):
        return self.xP

    def update(self, g, p, tau, priors):
        return self.xP


class Raises(Frozen):
    def predict(self, dt):
        raise RuntimeError("estimator blew up")


class WrongShape(Frozen):
    def update(self, g, p, tau, priors):
        return np.zeros(5), np.eye(6)


def test_a_python_estimator_that_fails_ends_its_trials_and_the_sweep_goes_on():
    kw = dict(grid={"target.speed": [3.0]}, trials=2, seed=SEED, overrides={"duration": 3.0}, progress=False)
    ok = netcatch.sweep(SCEN, estimator=Frozen, client="serial", **kw)
    assert list(ok.trials["status"]) == ["complete", "complete"]
    # The same trial as PursuitSim stepped by hand (the same code).
    ref = netcatch.PursuitSim(SCEN, seed=SEED + 1, overrides={"duration": 3.0, "target.speed": 3.0},
                              estimator=Frozen).run()
    row = ok.trials.iloc[1]
    assert (row["verdict"], row["shots_fired"], row["min_separation"]) == (
        ref["verdict"], ref["shots_fired"], ref["min_separation"])
    # On a 1-worker LocalCluster (forked: the test module's classes reach the worker).
    bad = netcatch.sweep(SCEN, estimator=Raises, n_workers=1, **kw)
    assert list(bad.trials["status"]) == ["estimator_error"] * 2
    assert "predict raised RuntimeError: estimator blew up" in bad.trials["message"].iloc[0]
    assert list(bad.points["valid"]) == [0] and list(bad.points["failed"]) == [2]
    shape = netcatch.sweep(SCEN, estimator=WrongShape, client="serial", **kw)
    assert set(shape.trials["status"]) <= {"estimator_error", "complete"}
    msg = shape.trials["message"][shape.trials["status"] == "estimator_error"]
    assert len(msg) and all("update" in m for m in msg), list(shape.trials["message"])
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.sweep(SCEN, estimator="plkf", client="serial", **kw)
    assert e.value.key == "estimator"


def test_the_scenario_warning_is_raised_once_in_the_client_not_by_every_task(capfd):
    # paper_field's fire.test = static warns (pursuit/scenario.h ScenarioWarnings) on every C++
    # batch call; sweep() warns once for the sweep, naming the grid points it holds at, and its tasks
    # (2 of one trial each at that point here) stay quiet, serially and on a forked worker.
    grid = {"fire.test": ["static", "time_of_flight"], "target.speed": [3.0]}
    kw = dict(grid=grid, trials=2, seed=SEED, overrides={**BASE, "duration": 3.0}, progress=False, chunk=1)
    with pytest.warns(UserWarning) as rec:
        r = netcatch.sweep(SCEN, client="serial", **kw)
    assert r.timing["tasks"] == 4 and list(r.trials["status"]) == ["complete"] * 4
    msgs = [w for w in rec if "fire.test = static" in str(w.message)]
    assert len(msgs) == 1, [str(w.message) for w in msgs]
    assert str(msgs[0].message).startswith("netcatch.sweep: fire.test = static")
    assert "(at grid points [0] of 2)" in str(msgs[0].message)
    assert msgs[0].filename == __file__, "attributed to the caller's line"
    # On a worker (forked: it inherits these settings, every warning printed to stderr, not pytest's
    # record; its stderr is captured here): the client's one line, no worker's.
    def to_stderr(message, category, filename, lineno, file=None, line=None):
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))

    capfd.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = to_stderr
        r = netcatch.sweep(SCEN, client=None, n_workers=1, **kw)
    assert r.timing["processes"] == 1 and list(r.trials["status"]) == ["complete"] * 4
    lines = [ln for ln in capfd.readouterr().err.splitlines() if "fire.test = static" in ln]
    assert len(lines) == 1 and "UserWarning: netcatch.sweep: fire.test = static" in lines[0], lines
