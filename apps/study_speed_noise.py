#!/usr/bin/env python3
"""Study (a) of issue 12: capture probability of paper_field against target speed x bearing noise,
every shot scored by the full net + contact (scorer.kind: full_net, the scenario's own), as a
netcatch.sweep on Dask. Writes OUT/trials.parquet, points.parquet, sweep.json, timing.json and
OUT/capture_speed_noise.png (heat map with Wilson 95 % intervals), and prints the table.

    PYTHONPATH=build/bindings python3 apps/study_speed_noise.py --out out/study_speed_noise      # full size
    PYTHONPATH=build/bindings python3 apps/study_speed_noise.py --small --out DIR                # CI size
    ... --client tcp://scheduler:8786    # on a cluster of your own (workers need netcatch installed)

Full size: target.speed 1..6 m/s (6 values; paper_field's target.max_speed is 6 m/s, so a 7 m/s
target would fly at 6 m/s: the random motion's speed hold is clipped there) x sensing.noise_sigma
0.002..0.04 rad (5 values; the filter keeps estimation.bearing_sigma = 0.01 rad), 100 trials per
point, 60 s trials: 3,000 trials; measured 0.8 s of one core per trial (2026-12-23: 1,750 trials in
1,415 s of CPU), so ~40 min of one core. --small: 2 x 2 points, 2 trials of 16 s.
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out/study_speed_noise")
    ap.add_argument("--small", action="store_true", help="the CI size (2 x 2 points, 2 trials, 16 s)")
    ap.add_argument("--trials", type=int, default=None)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--client", default=None, help="Dask scheduler address, or 'serial' (default: LocalCluster)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster processes (default: CPU count)")
    a = ap.parse_args(argv)

    import netcatch

    if a.small:
        speeds, noises, trials, overrides = [2.0, 6.0], [0.005, 0.03], 2, {"duration": 16.0}
    else:
        speeds, noises, trials, overrides = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [0.002, 0.005, 0.01, 0.02, 0.04], 100, {}
    trials = a.trials or trials
    # The filter keeps the scenario's estimation.bearing_sigma (0.01 rad): the study is how a filter
    # tuned for 0.01 rad copes with less and more bearing noise than it assumes.
    grid = {"target.speed": speeds, "sensing.noise_sigma": noises}
    res = netcatch.sweep("paper_field", grid=grid, trials=trials, seed=a.seed, client=a.client, n_workers=a.workers,
                         overrides=overrides, out=a.out)
    fig = netcatch.plots.sweep_heatmap(res, x="target.speed", y="sensing.noise_sigma")
    fig.savefig(f"{a.out}/capture_speed_noise.png", dpi=110)
    pts = res.points
    print(f"study_speed_noise: {len(res.trials)} trials of paper_field (full-net verdicts) on {res.timing['engine']} "
          f"in {res.timing['wall_seconds']:.1f} s; failed trials: {int((res.trials['status'] != 'complete').sum())}")
    print(pts[["target.speed", "sensing.noise_sigma", "captures", "valid", "capture_rate", "ci_low", "ci_high"]]
          .to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"tables and picture in {a.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
