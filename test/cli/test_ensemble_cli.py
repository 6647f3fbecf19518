"""An ensemble golden of the explicit default net shot through the full opening (issue 13, D3).

The golden is of the default net since 2026-12-25 (issue 9 D2: air drag, 250 g weights, nylon damping
as the split stage, spread 20 deg; regenerated then). The noise floor and the planted changes below
were measured on the drag-free net, the default until then (main 139934e and earlier), and were not
measured again for the new default.

    cli.ensemble     the ensemble of K launch twins against test/cli/golden/net_explicit_ensemble_d0.3.json

Why an ensemble: after ~0.06 s the explicit shot amplifies round-off (threads going slack and taut),
and from ~0.2 s a 1e-9 relative change of the launch moves the corners as much as a 1 % change of
the net's Young's modulus or corner mass (issue 13's notes): a single shot's golden through the
opening can only be given a tolerance that sees gross breakage. The chaos is noise around a mean
that the physics sets, so the golden is the mean (and the spread) of K twins of the shot whose
launch speeds differ by 1e-9 relative (seeded normal draws): a reordering of floating-point
operations gives K fresh twins, moving each mean by about its standard error std / sqrt(K), while a
change of the physics moves the mean systematically.

Quantities, at t = 0.1, 0.2, 0.25 and 0.3 s (the opening: the mouth is largest at ~0.21 s): the 12
corner coordinates (corners.csv) and mouth_fraction, corner_diagonal_m, pocket_area_m2 and
max_depth_m (opening.csv, net/opening.h), 64 in all, each from a 100 Hz output (the explicit
trajectory depends on output.rate_hz, so it is fixed here).

Tolerance (tolerance_of): |mean - golden mean| <= FACTOR x sqrt(2 / K) x golden std (+ 1e-12 m): FACTOR
= 5 standard errors of the difference of two K-means. The spread is checked too: each std within
SPREAD_RATIO = 2x of the golden's (a change that stops or sharpens the chaos). The noise floor,
measured with `--study` (K = 128; ensembles of seeds 2-5 stand for a reordering of the arithmetic,
which gives fresh twins): their means differ from seed 1's by 0.8-1.2 standard errors (SE) rms, at
most 2.5 over the 4 x 64 quantities; their stds by 0.77-1.25x. Same seed, same binary: bit-identical.

What it catches (planted, `--study` and the test itself, load ~10, 2026-12-24):
    change                 checks failed   largest      where
    launch.speed +1 %      64 of 128       3,900 SE     every quantity from 0.1 s; stds up to 5x
    net.young_modulus +1 % 19 of 128       11.7 SE      mouth_fraction at 0.1 s; 6.8 / 6.6 SE at 0.25 / 0.3 s
    net.corner_mass +1 %    1 of 128        5.3 SE      c1_x at 0.2 s only: marginal (3.1 / 2.6 SE at
                                                        0.25 / 0.3 s); a 0.5 % change of the corner
                                                        mass would be ~2.6 SE and pass (not run)
A 1 % change of the launch or of the threads' stiffness fails it at every time of the opening; of the
corner mass only at the edge of the tolerance. Cost: K shots of ~0.04 s plus a process each, ~10 s CPU.

The CVODE golden through the opening is a single Adams shot within 5x its measured chaos floor
(cli.cvode_golden, test_cvode_golden_cli.py: gross breakage only). Why not a CVODE ensemble like this
one (measured 2026-12-24, load ~9, release): an Adams shot to 0.25 s
costs 5.0 s CPU at rtol 1e-6 (8.7 s at 1e-7, 11.9 s at 1e-8), but no tolerance resolves the one
trajectory: rtol 1e-6 against 1e-8 differs by 3.6e-4 / 2.4e-3 / 3.8e-3 m (max over the corners) at
0.1 / 0.2 / 0.25 s and 1e-7 against 1e-8 by 4.8e-3 m at 0.25 s, as much as a 1e-9 launch twin at rtol
1e-6 (1.3e-4 / 1.0e-3 / 4.8e-3 m): the solver's own error is a launch perturbation the chaos
amplifies. A single CVODE golden would need the chaos-floor tolerance (~5 mm at 0.25 s), above what a
1 % change of the physics moves a single shot; a CVODE ensemble like this one would cost 128 x 5 s =
640 s CPU, and the 12 twins that fit in 60 s would have 3.3x the standard errors (young_modulus +1 %
at ~3.6 SE: not caught). BDF-KLU is slower still: at rtol 1e-6 it reached 0.22 s in 306 s CPU, when
its 900 s wall limit (solver.timeout) stopped it (load 9).

Regenerating (after a deliberate change of the dynamics; review the diff):
    NETCATCH_REGEN_GOLDEN=1 ctest --test-dir build -R cli.ensemble --output-on-failure
regeneration checks nothing and is reported as skipped by ctest (failed by pytest), never passed.

By hand: the noise floor and the planted changes,
    NETCATCH_BIN=build/apps/netcatch python3 test/cli/test_ensemble_cli.py --study
"""

import csv
import json
import math
import os
import random
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden" / "net_explicit_ensemble_d0.3.json"
REGEN_MARK = "NETCATCH_REGEN_GOLDEN: regenerated"

K = 128                     # twins
SEED = 1                    # of the twins' draws
PERTURBATION = 1e-9         # relative, of launch.speed and launch.corner_speed
TIMES = (0.1, 0.2, 0.25, 0.3)
OPENING = ("mouth_fraction", "corner_diagonal_m", "pocket_area_m2", "max_depth_m")
SHOT = ["solver.method=explicit", "output.rate_hz=100", "duration=0.3"]
BASE_SPEEDS = {"launch.speed": 20.0, "launch.corner_speed": 22.0}  # data/scenarios/net_default.yaml
FACTOR = 5.0
SPREAD_RATIO = 2.0


def twin_overrides(k, seed, speeds):
    """Twin k's launch: each speed times (1 + PERTURBATION z), z a seeded standard normal."""
    rng = random.Random(1_000_003 * seed + k)
    return [f"{key}={v * (1 + PERTURBATION * rng.gauss(0.0, 1.0))!r}" for key, v in speeds.items()]


def rows_at(path, times):
    """The rows of a CSV (header, float rows) at the given output times."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        rows = [[float(x) for x in row] for row in r]
    out = {}
    for t in times:
        k = min(range(len(rows)), key=lambda i: abs(rows[i][0] - t))
        assert abs(rows[k][0] - t) < 1e-9, f"{path}: no output at t = {t}"
        out[t] = dict(zip(head, rows[k]))
    return out


def shot(bin_, overrides, work, times=TIMES, config=None):
    """One `netcatch net` shot (config: a scenario, None = the default); its quantities {name: value} at
    `times` (64 at TIMES)."""
    cmd = [bin_, "net", *([str(config)] if config else []), "--quiet", "--out", str(work)]
    for s in overrides:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
    q = {}
    for t, row in rows_at(work / "corners.csv", times).items():
        for c in range(4):
            for a in "xyz":
                q[f"c{c}_{a}@{t:g}"] = row[f"c{c}_{a}"]
    for t, row in rows_at(work / "opening.csv", times).items():
        for name in OPENING:
            q[f"{name}@{t:g}"] = row[name]
    return q


def ensemble(extra=(), seed=SEED, k=K, speeds=None, jobs=2):
    """K twins of the shot (SHOT + extra); {quantity: (mean, std)} with std the sample std."""
    bin_ = netcatch_bin()
    speeds = dict(BASE_SPEEDS if speeds is None else speeds)
    with tempfile.TemporaryDirectory() as d:
        def one(i):
            return shot(bin_, [*SHOT, *extra, *twin_overrides(i, seed, speeds)], Path(d) / f"twin{i}")
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            twins = list(pool.map(one, range(k)))
    out = {}
    for name in twins[0]:
        v = [t[name] for t in twins]
        m = sum(v) / k
        out[name] = (m, math.sqrt(sum((x - m) ** 2 for x in v) / (k - 1)))
    return out


def tolerance_of(gold_std, k=K):
    """FACTOR standard errors of the difference of two K-twin means with spread gold_std."""
    return FACTOR * math.sqrt(2.0 / k) * gold_std + 1e-12


def z_scores(got, gold, k=K):
    """{quantity: (mean difference in standard errors, std ratio)} of got against gold."""
    out = {}
    for name, (gm, gs) in gold.items():
        m, s = got[name]
        se = math.sqrt(2.0 / k) * gs + 1e-12 / FACTOR
        out[name] = ((m - gm) / se, (s + 1e-300) / (gs + 1e-300))
    return out


def test_ensemble_golden_through_the_opening():
    got = ensemble()
    if os.environ.get("NETCATCH_REGEN_GOLDEN") == "1":
        GOLDEN.parent.mkdir(exist_ok=True)
        GOLDEN.write_text(json.dumps({
            "what": "mean and sample std of K launch twins of the explicit default shot (test_ensemble_cli.py)",
            "K": K, "seed": SEED, "perturbation": PERTURBATION, "shot": SHOT, "speeds": BASE_SPEEDS,
            "quantities": {n: {"mean": m, "std": s} for n, (m, s) in got.items()}}, indent=1) + "\n")
        pytest.fail(f"{REGEN_MARK} {GOLDEN}: review `git diff {GOLDEN}`, then rerun without NETCATCH_REGEN_GOLDEN",
                    pytrace=False)
    assert GOLDEN.is_file(), f"{GOLDEN} missing; regenerate with NETCATCH_REGEN_GOLDEN=1"
    g = json.loads(GOLDEN.read_text())
    assert (g["K"], g["seed"], g["perturbation"], g["shot"], g["speeds"]) == (K, SEED, PERTURBATION, SHOT, BASE_SPEEDS), \
        "the golden was made with another ensemble; regenerate"
    gold = {n: (q["mean"], q["std"]) for n, q in g["quantities"].items()}
    assert sorted(gold) == sorted(got), "the quantities differ from the golden's"
    bad = []
    for name, (z, ratio) in sorted(z_scores(got, gold).items(), key=lambda kv: -abs(kv[1][0])):
        gm, gs = gold[name]
        if abs(got[name][0] - gm) > tolerance_of(gs):
            bad.append(f"{name}: mean {got[name][0]!r}, golden {gm!r} ({z:+.1f} standard errors, tolerance "
                       f"{FACTOR:g}; golden std {gs:.3g})")
        if gs > 1e-12 and not (1 / SPREAD_RATIO <= ratio <= SPREAD_RATIO):
            bad.append(f"{name}: std {got[name][1]:.3g} = {ratio:.2f} x the golden's {gs:.3g} (allowed "
                       f"{1 / SPREAD_RATIO:g}-{SPREAD_RATIO:g}x)")
    assert not bad, (f"{len(bad)} of {2 * len(gold)} checks out of tolerance (if the change is intended, "
                     "regenerate with NETCATCH_REGEN_GOLDEN=1, see the top of test_ensemble_cli.py):\n  "
                     + "\n  ".join(bad[:20]))


def study():
    """The noise floor (ensembles of other seeds against seed SEED) and the planted changes."""
    import time
    t0 = time.time()
    ref = ensemble()
    print(f"ensemble of {K} twins: {time.time() - t0:.1f} s wall")
    cases = [(f"seed {s}", dict(seed=s)) for s in (2, 3, 4, 5)]
    cases += [("young_modulus +1 %", dict(extra=["net.young_modulus=2.525e9"])),
              ("corner_mass +1 %", dict(extra=["net.corner_mass=0.0505"])),
              ("launch.speed +1 %", dict(speeds={"launch.speed": 20.2, "launch.corner_speed": 22.0}))]
    print(f"{'case':22s} {'rms z':>6s} {'max|z|':>8s} {'quantity':>22s} {'n(|z|>F)':>9s} {'std ratio':>15s}   max |z| at t = "
          + " / ".join(f"{t:g}" for t in TIMES))
    for label, kw in cases:
        zs = z_scores(ensemble(**kw), ref)
        worst = max(zs, key=lambda n: abs(zs[n][0]))
        over = sum(abs(z) > FACTOR for z, _ in zs.values())
        ratios = [r for n, (_, r) in zs.items() if ref[n][1] > 1e-12]
        by_t = [max(abs(zs[n][0]) for n in zs if n.endswith(f"@{t:g}")) for t in TIMES]
        rms = math.sqrt(sum(z * z for z, _ in zs.values()) / len(zs))
        print(f"{label:22s} {rms:6.2f} {abs(zs[worst][0]):8.2f} {worst:>22s} {over:9d} {min(ratios):6.2f}-{max(ratios):5.2f}   "
              + " / ".join(f"{z:.1f}" for z in by_t))


if __name__ == "__main__":
    if sys.argv[1:] == ["--study"]:
        study()
    else:
        raise SystemExit(__doc__)
