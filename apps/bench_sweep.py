#!/usr/bin/env python3
"""Benchmark of netcatch.sweep on Dask distributed against `netcatch batch --jobs W` (issue 12, D5 goal:
1,000 trials on a 2-worker LocalCluster within 1.15x of the batch's wall time, per-task overhead
reported).

    PYTHONPATH=build/bindings python3 apps/bench_sweep.py --cli build/apps/netcatch [--trials 1000]
        [--workers 2] [--scenario paper_field] [--set duration=20] [--set scorer.kind=envelope] [--repeats 1]

The same trials both ways: the scenario with the --set overrides, seeds seed .. seed+N-1. The batch is
the CLI program (threads in one process, one envelope); the sweep is one grid point (the scenario's
own value of --grid-key, so the trials are the batch's) on an embedded LocalCluster of W processes,
timed with the cluster's start-up (what a user waits for) and without it (a cluster already up).
The runs alternate (batch, sweep, batch, sweep, ...) so that a change of machine load hits both;
the best of the repeats is compared. The sweep's rows are checked against the batch's (status,
verdict, shots, times): a speed figure of a sweep that ran other trials would mean nothing.
Prints absolute times and CPU seconds (the batch process; the sweep's client + scheduler + nannies +
worker processes, reaped when the cluster closes: a figure the machine's load does not change much),
ratios, the per-task overhead and the machine load; writes nothing but a
temporary batch folder (removed). Exit 1 when the tables differ; the ratio is reported, not asserted.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time


def cpu(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def load():
    try:
        return " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "?"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", default=os.environ.get("NETCATCH_CLI", "build/apps/netcatch"))
    ap.add_argument("--scenario", default="paper_field")
    ap.add_argument("--set", action="append", default=None, metavar="KEY=VALUE",
                    help="override (repeatable; default: duration=20, scorer.kind=envelope)")
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--chunk", type=int, default=None, help="trials per task (default: sweep's)")
    ap.add_argument("--grid-key", default="target.speed")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--start-method", default=None, help="LocalCluster worker start: fork | spawn | forkserver")
    a = ap.parse_args(argv)
    sets = a.set if a.set is not None else ["duration=20", "scorer.kind=envelope"]

    import warnings

    import netcatch
    import yaml

    # paper_field's fire.test = static is warned about by every batch call (pursuit/scenario.h
    # ScenarioWarnings): said once here, not once per task (forked workers inherit the filter).
    warnings.filterwarnings("ignore", message="fire.test = static")

    # pandas is imported here, before anything is timed: a one-time cost of the process (printed),
    # paid by a user's first sweep but not by the next ones, and not the engine's.
    t0 = time.perf_counter()
    import pandas  # noqa: F401
    import dask.distributed  # noqa: F401
    t_import = time.perf_counter() - t0

    overrides = {}
    for s in sets:
        k, _, v = s.partition("=")
        overrides[k] = yaml.safe_load(v)
    resolved = netcatch.resolve_scenario(a.scenario, overrides)
    node = resolved
    for part in a.grid_key.split("."):
        node = node[part]
    grid = {a.grid_key: [node]}

    print(f"bench_sweep: {a.trials} trials of {a.scenario} ({', '.join(sets)}), seeds {a.seed}..{a.seed + a.trials - 1}; "
          f"netcatch batch --jobs {a.workers} vs netcatch.sweep on LocalCluster({a.workers} processes); "
          f"{os.cpu_count()} CPUs, load {load()}; pandas + dask.distributed imported first in {t_import:.2f} s")
    batch_best = sweep_best = sweep_run_best = ext_best = math.inf
    batch_rows = sweep_res = None
    cpu_ratio = []
    for rep in range(a.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [a.cli, "batch", a.scenario, "--trials", str(a.trials), "--jobs", str(a.workers), "--seed",
                   str(a.seed), "--out", os.path.join(tmp, "b"), "--quiet"]
            for s in sets:
                cmd += ["--set", s]
            l0 = load()
            c0 = cpu(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            r = subprocess.run(cmd, capture_output=True, text=True)
            tb = time.perf_counter() - t0
            cb = cpu(resource.RUSAGE_CHILDREN) - c0
            if r.returncode not in (0, 3):
                print(f"bench_sweep: netcatch batch failed (exit {r.returncode}):\n{r.stderr}", file=sys.stderr)
                return 2
            with open(os.path.join(tmp, "b", "summary.json")) as f:
                batch_rows = json.load(f)["per_trial"]
        print(f"  [{rep + 1}] netcatch batch --jobs {a.workers}: {tb:8.2f} s wall, {cb:.1f} s CPU (load {l0} -> {load()})")
        l0 = load()
        c0 = cpu(resource.RUSAGE_SELF) + cpu(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        res = netcatch.sweep(a.scenario, grid=grid, trials=a.trials, seed=a.seed, overrides=overrides,
                             n_workers=a.workers, chunk=a.chunk, progress=False, start_method=a.start_method)
        ts = time.perf_counter() - t0
        cs = cpu(resource.RUSAGE_SELF) + cpu(resource.RUSAGE_CHILDREN) - c0  # workers reaped at close
        tm = res.timing
        cpu_ratio.append(cs / cb)
        print(f"  [{rep + 1}] netcatch.sweep LocalCluster({a.workers}): {ts:8.2f} s wall, of which cluster start-up "
              f"{tm['startup_seconds']:.2f} s, tasks {tm['tasks_seconds']:.2f} s, close {tm['close_seconds']:.2f} s, tables "
              f"{tm['tables_seconds']:.2f} s; {tm['tasks']} tasks of {tm['chunk']} trials, envelope builds "
              f"{tm['envelope_build_seconds']:.2f} s, "
              f"{tm['compute_seconds']:.1f} s in tasks ({tm['task_cpu_seconds']:.1f} s CPU), per-task overhead "
              f"{1e3 * tm['overhead_per_task_seconds']:.1f} ms; {cs:.1f} s CPU in all (client, scheduler, nannies, "
              f"workers; start method {tm['start_method']}) (load {l0} -> {load()})")
        # The same C++ batch inside this process (the extension the sweep's workers run): what of the
        # difference is Dask and what is the extension against the CLI binary.
        c0 = cpu(resource.RUSAGE_SELF)
        t0 = time.perf_counter()
        netcatch.batch(a.scenario, overrides, trials=a.trials, jobs=a.workers, seed=a.seed)
        tx, cx = time.perf_counter() - t0, cpu(resource.RUSAGE_SELF) - c0
        print(f"  [{rep + 1}] netcatch.batch(jobs={a.workers}) in this process: {tx:8.2f} s wall, {cx:.1f} s CPU "
              f"(load {load()})")
        ext_best = min(ext_best, tx)
        batch_best, sweep_best = min(batch_best, tb), min(sweep_best, ts)
        sweep_run_best = min(sweep_run_best, tm["run_seconds"])
        sweep_res = res

    # The same trials?
    t = sweep_res.trials
    bad = 0
    for ref, (_, got) in zip(batch_rows, t.iterrows()):
        for c in ("trial", "seed", "status", "verdict", "shots_fired"):
            if ref[c] != got[c]:
                bad += 1
        for c in ("t_capture", "t_first_fire", "min_separation", "mean_position_error"):
            want = math.nan if ref[c] is None else ref[c]
            if not (want == got[c] or (math.isnan(want) and math.isnan(got[c]))):
                bad += 1
    same = bad == 0 and len(batch_rows) == len(t)
    caps = int((t["verdict"] == "captured").sum())
    print(f"  same trials as the batch: {'yes' if same else f'NO ({bad} differing fields)'} "
          f"({len(t)} rows, {caps} captures, {int((t['status'] != 'complete').sum())} failed)")
    print(f"  ratio sweep / batch (best of {a.repeats}): {sweep_best / batch_best:.3f} with the cluster's start-up, "
          f"{sweep_run_best / batch_best:.3f} without (goal <= 1.15); batch {batch_best:.2f} s, sweep {sweep_best:.2f} s "
          f"(run {sweep_run_best:.2f} s); sweep / netcatch.batch in-process {sweep_best / ext_best:.3f}; CPU sweep / batch {', '.join(f'{x:.3f}' for x in cpu_ratio)}; load now {load()}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
