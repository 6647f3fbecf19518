"""A CVODE golden of the default net shot through the full opening (issue 13, D3).

    cli.cvode_golden   one Adams shot (rtol 1e-6) to 0.25 s against test/cli/golden/net_adams_d0.25.json

The shot: the drag-free net and launch (data/scenarios/net_drag_free.yaml: the default shot until
2026-12-25; this is a test of the CVODE path, and the default net's nylon damping, symplectic Euler's
split stage there, is the force law's dashpot at 80 rad/s for CVODE: a far stiffer system than the
one the floor below was measured on), solver.method adams, rtol
1e-6, atol 1e-8 m, 100 Hz output, 0.25 s (the mouth is largest at ~0.21 s). Quantities at t = 0.05,
0.1, 0.15, 0.2, 0.25 s: the 12 corner coordinates (corners.csv) and mouth_fraction, corner_diagonal_m
and max_depth_m (opening.csv, net/opening.h); pocket_area_m2 is left out (0 in the nominal shot, up to
0.026 m^2 in a twin at 0.25 s: a threshold, not a measurement).

Tolerance = FACTOR x the measured chaos floor, per time and per group. The floor: TWINS launch twins
of the same shot (launch.speed and launch.corner_speed x (1 + 1e-9 z), z seeded normal, as
cli.ensemble's), spread(t) = the largest |twin - nominal| over the twins (and, for the corners, over
the 12 coordinates: one figure per time). It is measured when the golden is made and recorded in
the golden file beside the nominal values; the test runs the nominal shot only (one Adams shot,
~5-7 s of CPU) and requires |value - golden| <= FACTOR x spread(t) for every quantity. Why a floor
and not a tolerance of the integrator: after ~0.06 s the threads' slack/taut switching amplifies any
perturbation, CVODE's own error included (rtol 1e-6 against 1e-8 differs by 3.8e-3 m at 0.25 s), so
a reordering of floating-point operations or an adaptive step decided the other way moves the shot
as a 1e-9 twin does. Measured floor (8 twins, 2026-12-24, release): corners 1.0e-7 / 4.8e-4 / 6.9e-4
/ 2.4e-3 / 5.5e-3 m at 0.05 / 0.1 / 0.15 / 0.2 / 0.25 s (the golden file has every figure).

What it catches (planted through the config, `--study`; the figure is the largest |change| in units
of the floor at each time, FACTOR = 5 fails):
    change                  0.05 s   0.1 s   0.15 s   0.2 s   0.25 s   (largest over the 15 quantities)
    gravity off             1.2e5    104     161      83      57       caught at every time
    net.damping_ratio x2    2760     10.7    33.5     11.9    7.0      caught at every time
    corner_mass +10 %       1662     5.3     19.2     9.7     2.2      caught to 0.2 s
    launch.speed +1 %       2.7e4    20.5    3.8      2.6     2.6      caught at 0.05 and 0.1 s
    young_modulus x2        2482     3.8     1.9      1.4     1.5      caught at 0.05 s only
    corner_mass +1 %        180      1.3     1.5      1.3     0.9      caught at 0.05 s only
    young_modulus +1 %      50       2.2     0.6      0.8     1.3      caught at 0.05 s only
    a thread's force sign   all 75 quantities fail, from 0.05 s (planted in net_dynamics.cc ThreadForce: corner
                            thread 0 pushes when taut; the net blows up, 1e67 m at 0.25 s, status still complete)
    fresh twins (seed 2)    0.45-1.64 (4 twins: the floor's own check, must stay below 5)
What it cannot catch: a 1 % change of the physics after ~0.1 s (inside the floor: cli.ensemble's 128
twin means do those, down to ~1 % of E and corner mass), nor a doubled Young's modulus after 0.05 s
(the taut-thread stretch is small either way; the opening's shape is set by the launch). Through the
opening it guards gross breakage of the solver path under tension: gravity, damping, masses, the
launch, the threads' force law.

Regenerating (after a deliberate change of the dynamics; review the diff):
    NETCATCH_REGEN_GOLDEN=1 ctest --test-dir build -R cli.cvode_golden --output-on-failure
shoots the nominal shot and the TWINS twins (~1 min CPU), writes the golden and checks nothing:
ctest reports it as skipped, pytest as failed, never passed.

By hand: the planted changes above and the floor's own check (fresh twins of another seed against
the golden, in units of the floor; they must stay below FACTOR):
    NETCATCH_BIN=build/apps/netcatch python3 test/cli/test_cvode_golden_cli.py --study
"""

import json
import os
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from cli_common import netcatch_bin
from test_ensemble_cli import BASE_SPEEDS, PERTURBATION, REGEN_MARK, shot, twin_overrides

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden" / "net_adams_d0.25.json"
CONFIG = HERE.parents[1] / "data" / "scenarios" / "net_drag_free.yaml"

SHOT = ["solver.method=adams", "solver.rtol=1e-6", "solver.atol=1e-8", "output.rate_hz=100", "duration=0.25"]
TIMES = (0.05, 0.1, 0.15, 0.2, 0.25)
OPENING = ("mouth_fraction", "corner_diagonal_m", "max_depth_m")
TWINS = 8        # launch twins that measure the floor
SEED = 1         # of their draws
FACTOR = 5.0     # tolerance = FACTOR x the floor


def group_of(name):
    """The floor group of a quantity: 'corners' (12 coordinates share one floor per time) or its metric."""
    return "corners" if name.startswith("c") and name[1].isdigit() else name.split("@")[0]


def run(extra=(), speeds=(), work=None):
    """The shot (SHOT + extra + speed overrides): its quantities and its stats.json."""
    bin_ = netcatch_bin()
    with tempfile.TemporaryDirectory() as d:
        out = Path(work or d) / "shot"
        q = shot(bin_, [*SHOT, *extra, *speeds], out, TIMES, config=CONFIG)
        stats = json.loads((out / "stats.json").read_text())
    q = {n: v for n, v in q.items() if not n.startswith("pocket_area_m2")}
    return q, stats


def floor_of(nominal, twins):
    """{group: {t: largest |twin - nominal|}}."""
    fl = {}
    for tw in twins:
        for n, v in tw.items():
            g, t = group_of(n), n.split("@")[1]
            fl.setdefault(g, {}).setdefault(t, 0.0)
            fl[g][t] = max(fl[g][t], abs(v - nominal[n]))
    return fl


def twins_of(seed, k, extra=(), jobs=2):
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return [q for q, _ in pool.map(lambda i: run(extra, twin_overrides(i, seed, BASE_SPEEDS)), range(k))]


def ratios(got, golden):
    """{quantity: |got - golden nominal| / floor} (in units of the floor of its group and time)."""
    fl, nom = golden["floor"], golden["nominal"]
    return {n: abs(got[n] - nom[n]) / fl[group_of(n)][n.split("@")[1]] for n in nom}


def test_cvode_golden_through_the_opening():
    got, stats = run()
    # The shot itself: complete, by the method asked for, to the end (keys read without defaults).
    assert stats["status"]["status"] == "complete", stats["status"]
    assert stats["status"]["t_reached"] == pytest.approx(0.25, abs=1e-12)
    assert stats["solver"]["method"] == "adams", stats["solver"]
    assert stats["solver"]["steps"] > 0 and stats["solver"]["err_test_fails"] >= 0
    if os.environ.get("NETCATCH_REGEN_GOLDEN") == "1":
        twins = twins_of(SEED, TWINS)
        GOLDEN.parent.mkdir(exist_ok=True)
        GOLDEN.write_text(json.dumps({
            "what": "the Adams default shot to 0.25 s and its chaos floor (test_cvode_golden_cli.py)",
            "shot": SHOT, "times": list(TIMES), "twins": TWINS, "seed": SEED, "perturbation": PERTURBATION,
            "speeds": BASE_SPEEDS, "factor": FACTOR, "steps": stats["solver"]["steps"],
            "floor": floor_of(got, twins), "nominal": got}, indent=1) + "\n")
        pytest.fail(f"{REGEN_MARK} {GOLDEN}: review `git diff {GOLDEN}`, then rerun without NETCATCH_REGEN_GOLDEN",
                    pytrace=False)
    assert GOLDEN.is_file(), f"{GOLDEN} missing; regenerate with NETCATCH_REGEN_GOLDEN=1"
    g = json.loads(GOLDEN.read_text())
    assert (g["shot"], g["times"], g["twins"], g["seed"], g["perturbation"], g["speeds"], g["factor"]) == \
        (SHOT, list(TIMES), TWINS, SEED, PERTURBATION, BASE_SPEEDS, FACTOR), "the golden was made otherwise; regenerate"
    assert sorted(g["nominal"]) == sorted(got), "the quantities differ from the golden's"
    for grp, by_t in g["floor"].items():
        assert sorted(by_t) == sorted(f"{t:g}" for t in TIMES), grp
        assert all(s > 0 for s in by_t.values()), f"a zero floor in {grp}: {by_t} (the twins did not differ)"
    bad = [f"{n}: {got[n]!r}, golden {g['nominal'][n]!r}: {r:.1f} x the floor "
           f"{g['floor'][group_of(n)][n.split('@')[1]]:.3g} (allowed {FACTOR:g})"
           for n, r in sorted(ratios(got, g).items(), key=lambda kv: -kv[1]) if not r <= FACTOR]
    assert not bad, (f"{len(bad)} of {len(got)} quantities outside {FACTOR:g} x the chaos floor (if the change is "
                     "intended, regenerate with NETCATCH_REGEN_GOLDEN=1, see the top of test_cvode_golden_cli.py):\n  "
                     + "\n  ".join(bad[:20]))


def study():
    """Fresh twins against the golden (the floor's check) and the planted changes, in units of the floor."""
    import time
    g = json.loads(GOLDEN.read_text())
    cases = [("young_modulus x2", ["net.young_modulus=5e9"]), ("young_modulus +1 %", ["net.young_modulus=2.525e9"]),
             ("damping_ratio x2", ["net.damping_ratio=0.2"]), ("corner_mass +10 %", ["net.corner_mass=0.055"]),
             ("corner_mass +1 %", ["net.corner_mass=0.0505"]), ("gravity off", ["gravity=[0, 0, 0]"]),
             ("launch.speed +1 %", ["launch.speed=20.2"])]
    print(f"{'case':26s} " + " ".join(f"{t:>8g}" for t in TIMES) + "   (largest |change| / floor at t; fails above "
          f"{FACTOR:g})")

    def line(label, r):
        by_t = [max(v for n, v in r.items() if n.endswith(f"@{t:g}")) for t in TIMES]
        print(f"{label:26s} " + " ".join(f"{x:8.3g}" for x in by_t), flush=True)

    t0 = time.time()
    for i, q in enumerate(twins_of(2, 4)):
        line(f"fresh twin {i} (seed 2)", ratios(q, g))
    with ThreadPoolExecutor(max_workers=2) as pool:
        for (label, _), (q, _) in zip(cases, pool.map(lambda c: run(c[1]), cases)):
            line(label, ratios(q, g))
    print(f"{time.time() - t0:.0f} s wall")


if __name__ == "__main__":
    if sys.argv[1:] == ["--study"]:
        sys.path.insert(0, str(HERE))
        study()
    else:
        raise SystemExit(__doc__)
