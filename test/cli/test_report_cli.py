"""apps/report.py, the README's measured tables regenerated from their commands (issue 13, D7).

Run by ctest (test/cli/CMakeLists.txt):
    cli.report   `apps/report.py --quick`: every section's table in the README's layout, each figure
                 the one its command wrote (read back from the command's own output folder), the
                 machine and the times recorded; bad arguments exit 2 and write nothing

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_report_cli.py -q
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
REPORT = REPO / "apps" / "report.py"


def report(*args, cwd=None):
    return subprocess.run([sys.executable, str(REPORT), *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=1800, cwd=cwd)


def md_table(md, title):
    """The rows (lists of cells) of the first table under '## title'."""
    part = md.split(f"## {title}", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in part.splitlines() if ln.startswith("|")]
    assert len(rows) >= 2 and set(rows[1]) <= set("|-"), f"no table under {title}"
    return [[c.strip() for c in r.strip("|").split("|")] for r in rows[2:]]


def test_report_quick(tmp_path):
    out = tmp_path / "rep"
    tests = Path(netcatch_bin()).resolve().parent.parent / "test" / "unit"  # the same build's test programs
    r = report("--quick", "--bin", netcatch_bin(), "--tests", tests, "--out", out)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    md = (out / "report.md").read_text()
    rep = json.loads((out / "report.json").read_text())
    assert md.startswith("# netcatch report (quick")
    assert f"{os.cpu_count()} cores" in md and "load before" in md
    assert rep["quick"] is True and rep["failed_commands"] == []
    assert set(rep["sections"]) == {"envelope", "loop", "paper_field", "integrators", "decisions",
                                    "calibration"}
    for name, sec in rep["sections"].items():
        assert sec["wall_seconds"] > 0 and sec["cpu_seconds"] >= 0, name
        assert f"({name}: " in md, f"{name}: its time is not printed"

    # envelope: the three README variants, each figure as the command's summary.json has it
    rows = md_table(md, "The flying envelope")
    s = json.loads((out / "envelope" / "validate" / "summary.json").read_text())
    assert [r[0] for r in rows] == ["static (the paper's A \\ B)", "time of flight, corner quadrilateral",
                                    f"time of flight, capture fraction {s['variants']['tof']['capture_fraction']:g}"]
    assert s["draws"] == 20
    for row, key in zip(rows, ("static", "tof_corners", "tof")):
        v = s["variants"][key]
        assert [float(x) for x in row[1:]] == pytest.approx(
            [v["accuracy"], v["false_fire_rate"], v["missed_opportunity_rate"]], abs=5e-5), key

    # loop: the four README rows; captured-trial rates and shots per trial from each batch
    rows = md_table(md, "Where the loop decides")
    # row 1 names the fraction the default table decides with (as envelope validate reports it)
    kappa = s["variants"]["tof"]["capture_fraction"]
    assert len(rows) == 4 and rows[0][0] == f"pursuit_default, tof {kappa:g}, default table"
    for k, row in enumerate(rows):
        b = json.loads((out / "loop" / f"batch{k}" / "summary.json").read_text())
        assert b["trials"] == 1
        assert float(row[1].split()[0]) == pytest.approx(b["capture_rate"], abs=5e-3)
        assert float(row[2]) == pytest.approx(b["mean_shots_fired"], abs=5e-3)
    cfg = (out / "loop" / "batch3" / "config.resolved.yaml").read_text()
    assert "rim_margin: 0.45" in cfg and "loop.json" in cfg, "row 4 is not the rim 0.45 m batch"

    # paper_field: static vs time of flight
    rows = md_table(md, "The cooperative pursuit loop")
    assert [r[0] for r in rows] == ["the paper's static envelope test", "the calibrated time-of-flight test"]
    for row, test in zip(rows, ("static", "time_of_flight")):
        b = json.loads((out / "paper_field" / test / "summary.json").read_text())
        assert float(row[1].split()[0]) == pytest.approx(100 * b["capture_rate"], abs=0.5)
        assert f"test: {test}" in (out / "paper_field" / test / "config.resolved.yaml").read_text()

    # integrators: one row per benchmarked method, steps as bench net's JSON
    rows = md_table(md, "Integrators and performance")
    bj = json.loads((out / "integrators" / "bench_net.json").read_text())
    assert [r[0] for r in rows] == [x["label"] for x in bj["integrators"]] == \
        ["explicit-se@1.0", "adams@1e-3", "bullet@1ms"]
    for row, x in zip(rows, bj["integrators"]):
        assert int(row[2].replace(",", "")) == x["stats"]["steps"]

    # decisions: one row per variant of the --from-runs validation, each figure as its summary.json has it
    rows = md_table(md, "Where the loop decides: the decision-state table")
    v = json.loads((out / "decisions" / "validate" / "summary.json").read_text())
    assert v["draws"] == 6 and [r[0] for r in rows] == list(v["variants"])
    for row in rows:
        sk = v["variants"][row[0]]["skill"]
        for cell, k in zip(row[1:], ("precision", "recall", "mcc")):
            assert cell == "-" if sk[k] is None else float(cell.split()[0]) == pytest.approx(sk[k], abs=5e-3), (row, k)
    for scen in ("paper_field", "pursuit_default"):
        assert (out / "decisions" / scen / "decisions.json").is_file() or \
            any((out / "decisions" / scen).glob("*/decisions.json")), f"{scen}: no decision log"

    # calibration: the quick run's one fit, each figure as calibrate_validation_test printed it
    rows = md_table(md, "Calibrating the launch to a measured shot")
    printed = (out / "calibration" / "calibrate_validation_test.txt").read_text()
    assert len(rows) == 1 and rows[0][0] == "spread, corner speed" and rows[0][4] == "passed"
    fit = rep["sections"]["calibration"]["figures"]["RecoversSpreadAndCornerSpeedOfTheDefaultNet"]
    assert [p["key"] for p in fit["params"]] == ["launch.spread_angle_deg", "launch.corner_speed"]
    for p in fit["params"]:
        line = next(ln for ln in printed.splitlines() if ln.split()[:1] == [p["key"]])
        assert float(line.split()[6]) == pytest.approx(p["fitted"]) and f"{p['fitted']:.5g}" in rows[0][2]
    assert rows[0][3] == str(fit["shots"]) and f"{fit['shots']} shots" in printed


@pytest.mark.parametrize("args,word", [
    (["--only", "bogus"], "--only"),
    (["--jobs", "0"], "--jobs"),
    (["--bin", "/nonexistent/netcatch"], "--bin"),
], ids=["only", "jobs", "bin"])
def test_report_bad_arguments(tmp_path, args, word):
    a = list(args)
    if "--bin" not in a:
        a += ["--bin", netcatch_bin()]
    r = report(*a, "--out", tmp_path / "rep", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert word in r.stderr
    assert list(tmp_path.iterdir()) == [], "bad arguments must write nothing"
