"""netcatch.envelope_build / envelope_validate: the envelope table build and its validation, in this
process as the CLI does or on the Dask engine of netcatch.sweep (issue 12, D5).

    t = netcatch.envelope_build(overrides={"table.shooter_vx": [-2, 0, 2, 4, 6, 8]}, out="fine.json",
                                client=None)                       # the nodes on a LocalCluster
    s = netcatch.envelope_validate(overrides={"validation.table": "fine.json"}, out="val", client=client)

client= says where the work runs:
  "cxx"       (the default) the C++ path of `netcatch envelope build|validate` in this process: the
              build's nodes one after another, the validation's truth shots in validation.jobs threads;
  None        an embedded dask.distributed LocalCluster of n_workers processes (as netcatch.sweep);
  a Client, a scheduler address (reached within `timeout` s or ConnectionError), a Cluster;
  "serial"    the engine's tasks one after another in this process (the reference of the tests).
The tasks are ranges of `chunk` consecutive grid nodes (one full-net shot each) or draws (default:
about 32 tasks per worker; a node of the default table is ~50 ms of CPU, so one node per task would
be mostly Dask's overhead). Every process prepares the same draws from
the same seed (validation.seed), so a draw's truth shots do not depend on where they ran; the
results are assembled and scored here by the same C++ code as the CLI's (EnvelopeTable::Assemble,
ScoreValidation). Hence the same table bytes and the same draws.csv rows on any engine; only
summary.json's wall_seconds differs, and on the engine summary.json has an "engine" entry: its name,
workers, tasks, and validation.jobs with used: false (the engine's tasks, one thread per worker, are
the parallelism; validation.jobs is the C++ path's threads). Setting validation.jobs (overrides or a
config dict) for the engine warns that it is not used.

Output: envelope_build(out=FILE) writes the table to FILE.incomplete-<pid> and renames it;
envelope_validate(out=DIR) writes the CLI's files (config.resolved.yaml, summary.json, draws.csv,
corners_S.csv; no picture: netcatch.plots draws one) into DIR.incomplete-<pid>-<k> renamed to DIR.
A failed node or task (a worker that died, a shot that failed) raises RuntimeError and nothing is
written. Bad input raises netcatch.ConfigError before anything runs: a bad config key or value,
chunk < 1, n_workers < 1, a bad timeout or start method, an `out` of the wrong kind; an unreachable
scheduler raises ConnectionError within `timeout`, nothing run or written.

Relative paths in the config (validation.table, target_mesh, validation.from_runs) are resolved in
the workers' working directory: the same as this process's on a LocalCluster; give absolute paths
(or data-folder names) for a cluster elsewhere, whose workers need the same netcatch installed.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import sys
import time
import warnings
from typing import Any, Dict, Optional

from . import _core
from .sweeps import (_check_engine_args, _check_int, _check_out_dir, _config_error, _engine, _progress_bar,
                     _scenario_for_workers, _write_staged)

# Per process (a worker keeps its plans across tasks): (kind, config, overrides) -> plan.
_PLANS: Dict[str, Any] = {}


def _plan(kind: str, config, overrides):
    key = json.dumps([kind, config, overrides], sort_keys=True, default=str)
    plan = _PLANS.get(key)
    if plan is None:
        plan = _PLANS[key] = (_core.EnvelopeBuildPlan if kind == "build" else _core.ValidationPlan)(config, overrides)
    return plan


def build_nodes(config, overrides, first: int, count: int):
    """Task: the full-net shots of grid nodes first .. first+count-1 (EnvelopeBuildPlan.node) in this
    process."""
    plan = _plan("build", config, overrides)
    return [plan.node(i) for i in range(first, first + count)]


def _spans(n: int, chunk: Optional[int], workers: int):
    """Tasks of `chunk` consecutive items (default: about 32 tasks per worker) as (first, count)."""
    if chunk is None:
        chunk = max(1, math.ceil(n / (32 * max(1, workers))))
    return [(first, min(chunk, n - first)) for first in range(0, n, chunk)]


def shoot_draws(config, overrides, first: int, count: int):
    """Task: the truth shots of draws first .. first+count-1 (ValidationPlan.shoot) in this process."""
    return _plan("validate", config, overrides).shoot(first, count)


def _run(engine, tasks, spans, what, progress, unit):
    """The tasks' results in task order; raises RuntimeError naming the first failed task."""
    bar = _progress_bar(progress, sum(n for _, n in spans), unit=unit, desc=f"netcatch.{what}")
    if engine.dashboard and (bar is not None or progress):
        print(f"netcatch.{what}: Dask dashboard at {engine.dashboard}", file=sys.stderr)
    results = [None] * len(tasks)
    try:
        for i, res in engine.run(tasks):
            if isinstance(res, BaseException):
                first, count = spans[i]
                raise RuntimeError(f"netcatch.{what}: the task of {unit}s {first} .. {first + count - 1} failed on "
                                   f"{engine.name} ({type(res).__name__}: {res}); nothing was written") from res
            results[i] = res
            if bar is not None:
                bar.update(spans[i][1])
    finally:
        if bar is not None:
            bar.close()
        engine.close()
    return results


def _out_file(out) -> Optional[pathlib.Path]:
    if out is None:
        return None
    p = pathlib.Path(out)
    if p.is_dir():
        raise _config_error("out", str(p), "is a folder, expected a file")
    return p


def _on_engine(client, n_workers, timeout, start_method, config, overrides, count, chunk, task, what, progress,
               unit):
    """Runs task(cfg, overrides, first, count) over spans of range(count) on the engine of `client`;
    returns the tasks' results concatenated in order (the build's nodes, the validation's shots) and
    where they ran ({"name", "workers", "tasks"})."""
    engine = _engine(client, n_workers or (os.cpu_count() or 1), timeout, start_method)
    cfg = _scenario_for_workers(config)
    spans = _spans(count, chunk, engine.n_workers)
    where = {"name": engine.name, "workers": engine.n_workers, "tasks": len(spans)}
    parts = _run(engine, [(task, (cfg, overrides, f, c)) for f, c in spans], spans, what, progress, unit)
    return [x for part in parts for x in part], where


def _sets_validation_jobs(config, overrides) -> bool:
    """True when the caller set validation.jobs (an override, or a config dict holding it); the shipped
    scenarios/envelope_validate.yaml sets it too, which is no request of the caller's."""
    if isinstance(overrides, dict) and "validation.jobs" in overrides:
        return True
    if isinstance(config, dict):
        v = config.get("validation")
        return "validation.jobs" in config or (isinstance(v, dict) and "jobs" in v)
    return False


def envelope_build(config=None, overrides=None, out=None, *, client="cxx", chunk: Optional[int] = None,
                   n_workers: Optional[int] = None, timeout: float = 10.0, progress: Optional[bool] = None,
                   start_method: Optional[str] = None):
    """Builds an envelope table (`netcatch envelope build`; module doc): config None (the shipped
    scenarios/envelope_default.yaml), a path or a dict; overrides as netcatch.run's; out: the table
    file; client: "cxx" | None | Client | address | Cluster | "serial"; chunk: grid nodes per task.
    Returns the EnvelopeTable."""
    plan = _core.EnvelopeBuildPlan(config, overrides)
    out_path = _out_file(out)
    n_workers, start_method = _check_engine_args(n_workers, timeout, start_method)
    if chunk is not None:
        chunk = _check_int("chunk", chunk, 1)
    if isinstance(client, str) and client == "cxx":
        table = plan.build()
    else:
        nodes, _ = _on_engine(client, n_workers, timeout, start_method, config, overrides, plan.num_nodes, chunk,
                              build_nodes, "envelope_build", progress, "node")
        table = plan.assemble(nodes)
    if out_path is not None:
        out_path.parent.mkdir(parents=True, exist_ok=True)
        tmp = out_path.with_name(f"{out_path.name}.incomplete-{os.getpid()}")
        try:
            table.write(str(tmp))
            os.replace(tmp, out_path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    return table


def envelope_validate(config=None, overrides=None, out=None, *, client="cxx", chunk: Optional[int] = None,
                      n_workers: Optional[int] = None, timeout: float = 10.0, progress: Optional[bool] = None,
                      start_method: Optional[str] = None) -> dict:
    """Validates an envelope table against the full net + contact verdict (`netcatch envelope
    validate`; module doc): config None (scenarios/envelope_validate.yaml), a path or a dict;
    out: a folder for the CLI's files; client: "cxx" | None | Client | address | Cluster | "serial";
    chunk: draws per task. Returns summary.json's dict."""
    plan = _core.ValidationPlan(config, overrides)
    out_path = _check_out_dir(out, "summary.json", "validation")
    n_workers, start_method = _check_engine_args(n_workers, timeout, start_method)
    if chunk is not None:
        chunk = _check_int("chunk", chunk, 1)
    if isinstance(client, str) and client == "cxx":
        summary = plan.validate()
    else:
        # The engine's tasks (one thread each) are the parallelism; validation.jobs is the threads of
        # the C++ path only. summary.json's "engine" says so; a caller who set it is told (once).
        if _sets_validation_jobs(config, overrides):
            warnings.warn(f"validation.jobs = {plan.jobs} is not used by netcatch.envelope_validate on the Dask "
                          f"engine (client={client!r}): its workers are the parallelism (n_workers, or the "
                          f"cluster's); client='cxx' runs validation.jobs threads", UserWarning, stacklevel=2)
        t0 = time.perf_counter()
        shots, where = _on_engine(client, n_workers, timeout, start_method, config, overrides, plan.num_draws,
                                  chunk, shoot_draws, "envelope_validate", progress, "draw")
        where["validation_jobs"] = {"value": plan.jobs, "used": False,
                                    "why": "the truth shots ran as the engine's tasks, one thread per worker"}
        summary = plan.finish(shots, time.perf_counter() - t0, json.dumps(where))
    if out_path is not None:
        _write_staged(out_path, lambda tmp: plan.write(str(tmp)))
    return summary


__all__ = ["envelope_build", "envelope_validate", "build_nodes", "shoot_draws"]
