"""netcatch.sweep: sweeps of seeded pursuit trials over a grid of config values, on Dask distributed (issue 12, D5).

    res = netcatch.sweep("paper_field", grid={"target.speed": [2, 4, 6], "sensing.noise_sigma": [0.005, 0.02]},
                         trials=50, seed=1000, out="out/speed_noise")
    res.trials        # tidy DataFrame: one row per trial (grid values, trial, seed, status, verdict, ...)
    res.points        # one row per grid point: captures / valid trials, capture_rate, ci_low, ci_high
    res.timing        # wall time, tasks, compute time in the tasks, per-task overhead

The engine. Every grid point (the Cartesian product of the grid's values, in the order given) runs
trials 0 .. trials-1; trial i uses the run seed `seed + i` (seed: the scenario's when None), exactly
as `netcatch batch` does, so a point's rows are the rows `netcatch batch --seed SEED --trials N`
gives with that point's values set (and every point sees the same seeds: common random numbers,
which make differences between points less noisy). The trials are cut into tasks of `chunk`
consecutive trials of one point; each task calls the C++ batch (netcatch.batch, the code of
`netcatch batch`, jobs=1) with the GIL released, reusing the envelope model its process already built
for the point's fire/gun settings (one full-net shot per process and setting, not per task).

Where the tasks run (client=):
  None        an embedded dask.distributed LocalCluster of `n_workers` processes (default: the CPU
              count), one thread each, closed afterwards; on Linux its workers are forked from this
              process (start_method="fork": ~0.5 s to start 2 workers against ~3 s for "spawn");
              Dask's worker profiler is off in it (QUIET_CLUSTER: ~15 % of the CPU of short trials);
  a Client    that client's cluster (LocalCluster, dask-jobqueue, Kubernetes, ...); its workers need
              the same netcatch installed;
  a str       a scheduler address ("tcp://host:8786"): connected within `timeout` s or ConnectionError;
  a Cluster   any object a Client accepts (it has scheduler_address);
  "serial"    no Dask: the tasks run one after another in this process (the reference the tests compare
              the clusters with).
The results do not depend on where the tasks ran or in which order they finished: rows are sorted by
(point, trial), and nothing wall-clock is in the tables (timing is apart, in res.timing / timing.json).

A Python estimator (estimator=, as for netcatch.PursuitSim) makes every trial a PursuitSim with it
plugged in (estimation.method: python): one that raises or returns a wrong shape ends its trial with
status estimator_error naming the method and pursuer, and the sweep goes on.

A failing trial is a row: status complete | non_finite | timeout | error | estimator_error (from the
C++ run), or task_error when the task itself failed (a worker that died, an envelope that could not
be built for a point); message says what. Capture rates and Wilson 95 % intervals are over the
trials with status complete, as in `netcatch batch`.

Output (out=DIR): trials.parquet, points.parquet, sweep.json (scenario, overrides, grid, trials, seed,
engine), timing.json. As the CLI does, they are written into DIR.incomplete-<pid>-<k> beside DIR and
renamed to DIR when the sweep has finished: an error or an interrupted sweep leaves no DIR (or the
previous one intact); a re-run replaces DIR whole.
Bad input raises netcatch.ConfigError (a ValueError naming key, value and expectation) before
anything runs or is written: an unknown grid key or a bad value (every grid point is resolved
first), an empty grid or an empty value list, trials < 1, chunk < 1, n_workers < 1, an `out` that is
a file or a non-empty folder that is not a sweep's.

Warnings of the scenario (pursuit/scenario.h ScenarioWarnings, e.g. fire.test = static) are raised
once per sweep in this process, naming the grid points they hold at when not all; the tasks do not
repeat them in the workers' logs.

Progress: with progress=None a tqdm bar is drawn when stderr is a terminal (progress=True always,
False never), and the Dask dashboard link is printed when the cluster has one (bokeh installed).
"""
from __future__ import annotations

import itertools
import json
import math
import os
import pathlib
import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import _core

Z95 = 1.959963984540054  # two-sided 95 % normal quantile (the C++ WilsonScore's z)

# Columns of the per-trial table after the point index and the grid keys (see TRIAL_UNITS).
TRIAL_COLUMNS = ["trial", "seed", "status", "message", "verdict", "t_capture", "t_first_fire", "shots_fired",
                 "min_separation", "mean_position_error"]
TRIAL_UNITS = {"point": "index", "trial": "index", "seed": "-", "status": "text", "message": "text",
               "verdict": "text", "t_capture": "s", "t_first_fire": "s", "shots_fired": "count",
               "min_separation": "m", "mean_position_error": "m"}
POINT_COLUMNS = ["trials", "valid", "failed", "captures", "capture_rate", "ci_low", "ci_high",
                 "mean_time_to_capture", "mean_shots_fired"]
POINT_UNITS = {"point": "index", "trials": "count", "valid": "count", "failed": "count", "captures": "count",
               "capture_rate": "-", "ci_low": "-", "ci_high": "-", "mean_time_to_capture": "s",
               "mean_shots_fired": "count"}

# Per process (a worker keeps its own across tasks): envelope key -> netcatch.PursuitEnvelope, and
# the envelope key of each (scenario, overrides) a task has resolved.
_ENVELOPES: Dict[str, Any] = {}
_KEYS: Dict[str, str] = {}


def _config_error(key: str, value: Any, expected: str) -> Exception:
    """A netcatch.ConfigError with the C++ message layout 'key: value expected'."""
    e = _core.ConfigError(f"{key}: {value} {expected}")
    e.key, e.value, e.expected = key, str(value), expected
    return e


def wilson(k: int, n: int, z: float = Z95):
    """Wilson score interval (lo, hi) of k successes in n trials; (0, 1) when n = 0; exactly 0 (1)
    at k = 0 (k = n) (the C++ WilsonScore of core/skill.h, which netcatch batch uses)."""
    if n <= 0:
        return 0.0, 1.0
    p, z2 = k / n, z * z
    den = 1 + z2 / n
    centre = (p + z2 / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / den
    return (0.0 if k <= 0 else max(0.0, centre - half)), (1.0 if k >= n else min(1.0, centre + half))


# ---------------------------------------------------------------------------------------------
# The task (runs on a worker, or in this process for client="serial")


def _envelope_key(cfg: dict) -> str:
    return json.dumps([cfg["fire"], cfg["gun"]], sort_keys=True)


def run_chunk(scenario, overrides: dict, seed: int, first: int, count: int) -> dict:
    """Trials first .. first+count-1 of one grid point (run seeds seed+first ...): the C++ batch with
    jobs=1 and this process's envelope for the point's fire/gun settings. Never raises: a failure
    becomes `count` rows with status task_error."""
    t0, c0 = time.perf_counter(), time.process_time()
    build = 0.0
    try:
        point = json.dumps([scenario, overrides], sort_keys=True, default=str)
        key = _KEYS.get(point)
        if key is None:
            key = _KEYS[point] = _envelope_key(_core.resolve_scenario(scenario, overrides))
        env = _ENVELOPES.get(key)
        if env is None:
            env = _core.pursuit_envelope(scenario, overrides)
            _ENVELOPES[key] = env
            build = env.build_seconds
        b = _quiet(_core.batch, scenario, overrides, trials=count, jobs=1, seed=seed + first, envelope=env)
        rows = []
        for r in b["per_trial"]:
            r = dict(r)
            r["trial"] = first + r["trial"]
            rows.append(r)
    except Exception as e:  # noqa: BLE001 - every failure is reported as rows, the sweep goes on
        rows = [_failed_row(first + i, seed + first + i, f"{type(e).__name__}: {e}") for i in range(count)]
    return {"rows": rows, "compute_seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
            "envelope_build_seconds": build, "pid": os.getpid()}


def _summary_row(trial: int, seed: int, summary: dict) -> dict:
    """The batch row of one trial's summary (ToBatchRow of pursuit/src/run_output.cc: the mean of
    the pursuers' finite mean position errors, in pursuer order)."""
    errs = [e for e in summary.get("mean_position_error", []) if e is not None and math.isfinite(e)]
    mean = math.nan
    if errs:
        acc = 0.0
        for e in errs:
            acc += e
        mean = acc / len(errs)
    st = summary["status"]
    return {"trial": trial, "seed": seed, "status": st["status"], "message": st.get("message", ""),
            "verdict": summary["verdict"], "t_capture": summary.get("t_capture"),
            "t_first_fire": summary.get("t_first_fire"), "shots_fired": summary["shots_fired"],
            "min_separation": summary.get("min_separation"), "mean_position_error": mean}


def run_chunk_python(scenario, overrides: dict, seed: int, first: int, count: int, estimator,
                     uses_comms: bool) -> dict:
    """run_chunk for a Python estimator (estimation.method: python): each trial is a
    netcatch.PursuitSim stepped to the end with `estimator` plugged in. A trial whose estimator raises
    or returns a wrong shape ends with status estimator_error naming it; the others go on."""
    t0, c0 = time.perf_counter(), time.process_time()
    rows = []
    for i in range(count):
        trial, s = first + i, seed + first + i
        try:
            sim = _quiet(_core.PursuitSim, scenario, seed=s, overrides=overrides, estimator=estimator,
                         estimator_uses_comms=uses_comms)
            rows.append(_summary_row(trial, s, sim.run()))
        except Exception as e:  # noqa: BLE001 - a trial that cannot be built is a row (as in the C++ batch)
            rows.append({**_failed_row(trial, s, f"{type(e).__name__}: {e}"), "status": "error"})
    return {"rows": rows, "compute_seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
            "envelope_build_seconds": 0.0, "pid": os.getpid()}


def _warn_once(scen, base: dict, keys: list, points: list) -> None:
    """The scenario's warnings (fire.test = static, ...) once per sweep, here in the client, naming the
    grid points they hold at when not all; the tasks do not repeat them (_quiet)."""
    where: Dict[str, list] = {}
    for pi, vals in enumerate(points):
        for w in _core.scenario_warnings(scen, {**base, **dict(zip(keys, vals))}):
            where.setdefault(w, []).append(pi)
    for w, pts in where.items():
        at = "" if len(pts) == len(points) else f" (at grid points {pts} of {len(points)})"
        warnings.warn(f"netcatch.sweep: {w}{at}", UserWarning, stacklevel=3)


def _quiet(call, *args, **kwargs):
    """call(...) without the scenario warnings the C++ run raises on every call (UserWarning; the only
    warnings of batch() / PursuitSim): sweep() warned them once (_warn_once). A worker runs one task at
    a time (threads_per_worker=1), so catch_warnings' process-wide state is not shared with another task."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return call(*args, **kwargs)


def _failed_row(trial: int, seed: int, message: str) -> dict:
    return {"trial": trial, "seed": seed, "status": "task_error", "message": message, "verdict": "none",
            "t_capture": None, "t_first_fire": None, "shots_fired": 0, "min_separation": None,
            "mean_position_error": None}


# ---------------------------------------------------------------------------------------------
# Input checks


def _check_grid(grid) -> Dict[str, list]:
    if not isinstance(grid, dict):
        raise _config_error("grid", repr(grid), "must be a dict {dotted config key: [values, ...]}")
    if not grid:
        raise _config_error("grid", "{}", "must name at least one config key with at least one value")
    out = {}
    for k, v in grid.items():
        if not isinstance(k, str) or not k:
            raise _config_error("grid", repr(k), "keys must be dotted config keys (str), e.g. 'target.speed'")
        if k in ("seed",):
            raise _config_error(f"grid.{k}", repr(v), "cannot be swept: trial i runs with seed + i (use seed=)")
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            raise _config_error(f"grid.{k}", repr(v), "must be a list of values")
        vals = list(v.tolist() if isinstance(v, np.ndarray) else v)
        vals = [x.item() if isinstance(x, np.generic) else x for x in vals]
        if not vals:
            raise _config_error(f"grid.{k}", "[]", "must hold at least one value")
        out[k] = vals
    return out


def _check_int(name: str, v, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise _config_error(name, repr(v), f"must be an integer >= {lo}")
    return int(v)


def _scenario_for_workers(scenario):
    """A scenario the workers can resolve: paths made absolute (their cwd may differ)."""
    if isinstance(scenario, (str, os.PathLike)):
        s = os.fspath(scenario)
        if os.path.exists(s):
            return os.path.abspath(s)
        return s
    return scenario


def _check_out_dir(out, marker: str, what: str) -> Optional[pathlib.Path]:
    """An output folder `out` (None: none) that is new, empty or a previous one of the same kind
    (it holds `marker`); ConfigError naming `out` otherwise."""
    if out is None:
        return None
    p = pathlib.Path(out)
    if p.exists() and not p.is_dir():
        raise _config_error("out", str(p), f"is a file; expected a folder for the {what}'s files")
    if p.is_dir() and any(p.iterdir()) and not (p / marker).is_file():
        raise _config_error("out", str(p), f"is a non-empty folder that is not a {what}'s (no {marker}); "
                            f"expected a new folder, an empty one or a previous {what}'s")
    return p


def _write_staged(out: pathlib.Path, write):
    """write(tmp) into OUT.incomplete-<pid>-<k> beside OUT, then renames it to OUT (the CLI's way:
    OUT appears whole or not at all; a previous OUT is replaced whole; temporary folders of killed
    runs are removed)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=f"{out.name}.incomplete-{os.getpid()}-", dir=out.parent))
    try:
        write(tmp)
        if out.exists():
            old = out.with_name(f"{out.name}.incomplete-{os.getpid()}-old")
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    for stale in out.parent.glob(f"{out.name}.incomplete-*"):
        shutil.rmtree(stale, ignore_errors=True)


def _check_out(out) -> Optional[pathlib.Path]:
    p = _check_out_dir(out, "sweep.json", "sweep")
    if p is None:
        return None
    try:
        import pyarrow  # noqa: F401
    except ImportError as e:
        raise ImportError("netcatch.sweep(out=...) writes Parquet: it needs pyarrow (pip install pyarrow)") from e
    return p


# ---------------------------------------------------------------------------------------------
# Engines


class _Engine:
    """Where the tasks run: submit(args list) -> iterator of (index, result or exception)."""

    name = "serial"
    n_workers = 1
    dashboard = None

    def run(self, tasks):
        for i, (fn, a) in enumerate(tasks):
            yield i, fn(*a)

    def close(self):
        pass


# The embedded LocalCluster's Dask settings (its processes inherit them): the workers' statistical
# profiler, which samples every thread's stack every 10 ms, off; the event-loop tick check (20 ms)
# and the system monitor (500 ms) slowed down. Measured (apps/bench_sweep.py's trials, 400 of them
# on 2 workers at load 12): the profiler thread's CPU is counted in the worker process, and the
# three cost 1.4 s of 8.5 s of CPU (tasks 7.15 -> 6.15 s, the rest 1.4 -> 1.0 s; wall 17.2 -> 14.6
# s). A cluster the user brings keeps its own settings (the same keys in its Dask config).
QUIET_CLUSTER = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s"}


class _DaskEngine(_Engine):
    def __init__(self, client, n_workers, timeout, start_method):
        try:
            from dask import distributed as dd
        except ImportError as e:
            raise ImportError("netcatch.sweep runs on Dask distributed: pip install 'dask[distributed]' "
                              "(or client='serial' to run in this process)") from e
        self._dd = dd
        self._owned = []
        if client is None:
            import logging

            try:
                import bokeh  # noqa: F401
                dash = "127.0.0.1:0"
            except ImportError:
                dash = None  # no dashboard without bokeh (and no warning about it)
            import dask

            with dask.config.set({"distributed.worker.multiprocessing-method": start_method, **QUIET_CLUSTER}):
                cluster = dd.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                          host="127.0.0.1", dashboard_address=dash,
                                          # a failed task is a task_error row; the workers' heartbeat
                                          # complaints while the cluster closes are not news
                                          silence_logs=logging.CRITICAL)
            self._owned.append(cluster)
            self.client = dd.Client(cluster, timeout=timeout)
            self._owned.insert(0, self.client)
            self.name = f"LocalCluster({n_workers} processes)"
            self.start_method = start_method
        elif isinstance(client, dd.Client):
            self.client = client
            self.name = f"Client({client.scheduler.address})"
        else:
            what = client if isinstance(client, str) else getattr(client, "scheduler_address", repr(client))
            try:
                self.client = dd.Client(client, timeout=timeout)
            except (OSError, TimeoutError) as e:
                raise ConnectionError(f"netcatch.sweep: could not reach the Dask scheduler at {what} within "
                                      f"{timeout:g} s ({type(e).__name__}: {e}); nothing was run or written") from None
            self._owned.append(self.client)
            self.name = f"Client({what})"
        try:
            self.n_workers = max(1, len(self.client.scheduler_info()["workers"]))
        except Exception:  # noqa: BLE001 - informative only
            self.n_workers = 0
        self.dashboard = getattr(self.client, "dashboard_link", None) if self._has_dashboard() else None

    def _has_dashboard(self):
        try:
            return bool(self.client.scheduler_info().get("services", {}).get("dashboard"))
        except Exception:  # noqa: BLE001
            return False

    def run(self, tasks):
        futures = [self.client.submit(fn, *a, pure=False) for fn, a in tasks]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for f in self._dd.as_completed(futures):
                i = index[f.key]
                if f.status == "finished":
                    yield i, f.result()
                else:
                    e = f.exception()
                    yield i, e if isinstance(e, BaseException) else RuntimeError(str(e))
                f.release()
        finally:
            self.client.cancel([f for f in futures if not f.done()])

    def close(self):
        for o in self._owned:
            try:
                o.close()
            except Exception:  # noqa: BLE001 - closing a cluster that is going anyway
                pass


def _check_engine_args(n_workers, timeout, start_method):
    """The engine's arguments checked (ConfigError naming the argument): (n_workers or None,
    start_method with its default)."""
    if n_workers is not None:
        n_workers = _check_int("n_workers", n_workers, 1)
    if start_method is None:
        start_method = "fork" if sys.platform.startswith("linux") else "spawn"
    if start_method not in ("fork", "spawn", "forkserver"):
        raise _config_error("start_method", repr(start_method), "must be one of: fork, spawn, forkserver")
    if isinstance(timeout, bool) or not (isinstance(timeout, (int, float)) and timeout > 0):
        raise _config_error("timeout", repr(timeout), "must be a number of seconds > 0")
    return n_workers, start_method


def _engine(client, n_workers, timeout, start_method):
    if isinstance(client, str) and client == "serial":
        return _Engine()
    return _DaskEngine(client, n_workers, timeout, start_method)


# ---------------------------------------------------------------------------------------------
# The sweep


@dataclass
class SweepResult:
    """The tables of a sweep (see the module doc); path: where they were written (None: not)."""

    trials: Any = field(repr=False)
    points: Any = field(repr=False)
    grid: Dict[str, list]
    seed: int
    scenario: Any
    overrides: Dict[str, Any]
    timing: Dict[str, Any]
    path: Optional[pathlib.Path] = None


def _progress_bar(progress, total, unit="trial", desc="netcatch.sweep"):
    show = sys.stderr.isatty() if progress is None else bool(progress)
    if not show:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit=unit, desc=desc, file=sys.stderr)


def sweep(scenario=None, grid=None, trials: int = 1, seed: Optional[int] = None, client=None, *,
          overrides=None, out=None, chunk: Optional[int] = None, n_workers: Optional[int] = None,
          timeout: float = 10.0, progress: Optional[bool] = None, start_method: Optional[str] = None,
          estimator=None, estimator_uses_comms: bool = False) -> SweepResult:
    """Runs `trials` seeded trials of `scenario` at every point of `grid` (module doc).

    scenario: a data/scenarios name, a path, a dict of keys or None (pursuit_default), as netcatch.run;
    grid: {dotted config key: [values]}; trials: per point; seed: run seed of trial 0 (trial i: seed + i;
    None: the scenario's); client: None | Client | address | Cluster | "serial"; overrides: applied
    under every point; out: folder for the Parquet tables; chunk: trials per task (default: about 32
    tasks per worker over the sweep); n_workers: of the embedded LocalCluster (default os.cpu_count());
    timeout: s to reach a scheduler; progress: the tqdm bar (None: when stderr is a terminal);
    start_method: how the embedded LocalCluster starts its worker processes, "fork" (default on
    Linux: ~0.5 s, the workers are copies of this process) or "spawn" / "forkserver" (~3 s: fresh
    interpreters; use one of them if this process holds threads of its own or GL contexts);
    estimator, estimator_uses_comms: a Python estimator as for netcatch.PursuitSim (every trial a
    PursuitSim with it plugged in; it must pickle to reach the workers)."""
    import pandas as pd

    grid = _check_grid(grid)
    trials = _check_int("trials", trials, 1)
    n_workers, start_method = _check_engine_args(n_workers, timeout, start_method)
    if chunk is not None:
        chunk = _check_int("chunk", chunk, 1)
    if estimator is not None and not callable(estimator):
        raise _config_error("estimator", repr(estimator), "must be callable: estimator(pursuer) -> an object "
                            "with initialise / predict / update (as for netcatch.PursuitSim)")
    base = dict(_flatten_overrides(overrides))
    scen = _scenario_for_workers(scenario)
    keys = list(grid)
    points = list(itertools.product(*(grid[k] for k in keys)))
    # Every point is resolved here (the C++ schema): an unknown key or a bad value fails before
    # anything runs, with the ConfigError of the CLI.
    for vals in points:
        _core.resolve_scenario(scen, {**base, **dict(zip(keys, vals))})
    _warn_once(scen, base, keys, points)
    resolved = _core.resolve_scenario(scen, base, seed)
    seed0 = int(resolved["seed"])
    out_path = _check_out(out)

    t_start = time.perf_counter()
    engine = _engine(client, n_workers or (os.cpu_count() or 1), timeout, start_method)
    t_ready = time.perf_counter()
    total = len(points) * trials
    if chunk is None:
        chunk = max(1, min(trials, math.ceil(total / (32 * max(1, engine.n_workers)))))
    tasks, spans = [], []
    for pi, vals in enumerate(points):
        ov = {**base, **dict(zip(keys, vals))}
        for first in range(0, trials, chunk):
            count = min(chunk, trials - first)
            if estimator is None:
                tasks.append((run_chunk, (scen, ov, seed0, first, count)))
            else:
                tasks.append((run_chunk_python, (scen, ov, seed0, first, count, estimator, bool(estimator_uses_comms))))
            spans.append((pi, first, count))
    bar = _progress_bar(progress, total)
    if engine.dashboard and (bar is not None or progress):
        print(f"netcatch.sweep: Dask dashboard at {engine.dashboard}", file=sys.stderr)
    results: List[Optional[dict]] = [None] * len(tasks)
    compute = build = cpu = 0.0
    pids = set()
    try:
        for i, res in engine.run(tasks):
            pi, first, count = spans[i]
            if isinstance(res, BaseException):
                msg = f"{type(res).__name__}: {res}"
                res = {"rows": [_failed_row(first + k, seed0 + first + k, msg) for k in range(count)],
                       "compute_seconds": 0.0, "cpu_seconds": 0.0, "envelope_build_seconds": 0.0, "pid": None}
            results[i] = res
            compute += res["compute_seconds"]
            cpu += res["cpu_seconds"]
            build += res["envelope_build_seconds"]
            pids.add(res["pid"])
            if bar is not None:
                bar.update(count)
        t_done = time.perf_counter()
    finally:
        if bar is not None:
            bar.close()
        engine.close()
    t_end = time.perf_counter()

    rows = []
    for (pi, _first, _count), res in zip(spans, results):
        for r in res["rows"]:
            rows.append({"point": pi, **dict(zip(keys, points[pi])), **{c: r[c] for c in TRIAL_COLUMNS}})
    df = pd.DataFrame(rows, columns=["point", *keys, *TRIAL_COLUMNS])
    for c in ("t_capture", "t_first_fire", "min_separation", "mean_position_error"):
        df[c] = pd.to_numeric(df[c], errors="coerce").astype("float64")
    df["shots_fired"] = df["shots_fired"].astype("int64")
    df["seed"] = df["seed"].astype("uint64")
    df = df.sort_values(["point", "trial"], kind="stable").reset_index(drop=True)
    df.attrs["units"] = {**TRIAL_UNITS, **{k: "grid value" for k in keys}}
    pts = _points_table(df, keys, points)
    t_tables = time.perf_counter()

    wall = t_end - t_start
    timing = {
        "engine": engine.name, "n_workers": engine.n_workers, "tasks": len(tasks), "chunk": chunk,
        "trials": total, "wall_seconds": wall, "startup_seconds": t_ready - t_start,
        "run_seconds": t_end - t_ready, "tasks_seconds": t_done - t_ready, "close_seconds": t_end - t_done,
        "tables_seconds": t_tables - t_end, "compute_seconds": compute, "task_cpu_seconds": cpu,
        "envelope_build_seconds": build, "start_method": getattr(engine, "start_method", None),
        "processes": len(pids - {None}),
        # What the engine added per task: worker-seconds available from the cluster's start to the
        # last result, less the seconds spent inside the tasks, over the tasks (includes workers
        # idle in the tail; not the cluster's close).
        "overhead_per_task_seconds": max(0.0, ((t_done - t_ready) * max(1, engine.n_workers) - compute) / len(tasks)),
    }
    result = SweepResult(trials=df, points=pts, grid=grid, seed=seed0, scenario=scen, overrides=base,
                         timing=timing)
    if out_path is not None:
        _write(out_path, result)
        result.path = out_path
    return result


def _flatten_overrides(overrides):
    if overrides is None:
        return {}
    if isinstance(overrides, dict):
        flat = {}

        def walk(prefix, d):
            for k, v in d.items():
                key = f"{prefix}.{k}" if prefix else str(k)
                if isinstance(v, dict):
                    walk(key, v)
                else:
                    flat[key] = v

        walk("", overrides)
        return flat
    raise _config_error("overrides", repr(overrides), "must be a dict {dotted key: value} (or None)")


def _points_table(df, keys, points):
    import pandas as pd

    rows = []
    for pi, vals in enumerate(points):
        d = df[df["point"] == pi]
        ok = d[d["status"] == "complete"]
        cap = ok[ok["verdict"] == "captured"]
        n, k = len(ok), len(cap)
        lo, hi = wilson(k, n)
        rows.append({"point": pi, **dict(zip(keys, vals)), "trials": len(d), "valid": n, "failed": len(d) - n,
                     "captures": k, "capture_rate": k / n if n else float("nan"), "ci_low": lo, "ci_high": hi,
                     "mean_time_to_capture": float(cap["t_capture"].mean()) if k else float("nan"),
                     "mean_shots_fired": float(ok["shots_fired"].mean()) if n else float("nan")})
    pts = pd.DataFrame(rows, columns=["point", *keys, *POINT_COLUMNS])
    pts.attrs["units"] = {**POINT_UNITS, **{k: "grid value" for k in keys}}
    pts.attrs["ci_method"] = "Wilson score, 95 %, over the trials that completed"
    return pts


def _write(out: pathlib.Path, res: SweepResult):
    """The sweep's tables into OUT, whole or not at all (_write_staged)."""

    def write(tmp: pathlib.Path):
        res.trials.to_parquet(tmp / "trials.parquet", index=False)
        res.points.to_parquet(tmp / "points.parquet", index=False)
        meta = {"scenario": res.scenario if not isinstance(res.scenario, os.PathLike) else os.fspath(res.scenario),
                "overrides": res.overrides, "grid": res.grid, "trials": int(res.trials.groupby("point").size().max()),
                "seed": res.seed, "seeds": "trial i runs with seed + i at every grid point",
                "ci_method": res.points.attrs["ci_method"], "netcatch_version": _core.__version__,
                "units": {"trials": res.trials.attrs["units"], "points": res.points.attrs["units"]}}
        (tmp / "sweep.json").write_text(json.dumps(meta, indent=2, default=str) + "\n")
        (tmp / "timing.json").write_text(json.dumps(res.timing, indent=2) + "\n")

    _write_staged(out, write)


def load_sweep(path) -> SweepResult:
    """Reads a folder written by sweep(out=...)."""
    import pandas as pd

    p = pathlib.Path(path)
    if not (p / "sweep.json").is_file():
        raise FileNotFoundError(f"{p}: not a netcatch.sweep folder (no sweep.json)")
    meta = json.loads((p / "sweep.json").read_text())
    trials = pd.read_parquet(p / "trials.parquet")
    points = pd.read_parquet(p / "points.parquet")
    trials.attrs["units"], points.attrs["units"] = meta["units"]["trials"], meta["units"]["points"]
    points.attrs["ci_method"] = meta["ci_method"]
    timing = json.loads((p / "timing.json").read_text()) if (p / "timing.json").is_file() else {}
    return SweepResult(trials=trials, points=points, grid=meta["grid"], seed=meta["seed"], scenario=meta["scenario"],
                       overrides=meta["overrides"], timing=timing, path=p)


__all__ = ["sweep", "load_sweep", "SweepResult", "wilson", "run_chunk", "run_chunk_python"]
