"""apps/report.py, the README's measured tables regenerated from their commands (issue 13, D7).

Run by ctest (test/cli/CMakeLists.txt):
    cli.report   `apps/report.py --quick`: every section's table in the README's layout, each figure
                 the one its command wrote (read back from the command's own output folder), the
                 machine and the times recorded; bad arguments exit 2 and write nothing

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_report_cli.py -q
"""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
REPORT = REPO / "apps" / "report.py"


def report(*args, cwd=None):
    return subprocess.run([sys.executable, str(REPORT), *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=1800, cwd=cwd)


def md_tables(md, title):
    """The tables under '## title', each as its rows (lists of cells) below the header."""
    part = md.split(f"## {title}", 1)[1].split("\n## ", 1)[0]
    tables, cur = [], None
    for ln in part.splitlines() + [""]:
        if ln.startswith("|"):
            cur = (cur or []) + [ln]
        elif cur:
            assert len(cur) >= 2 and set(cur[1]) <= set("|-"), f"a malformed table under {title}"
            tables.append([[c.strip() for c in r.strip("|").split("|")] for r in cur])
            cur = None
    assert tables, f"no table under {title}"
    return tables


def md_table(md, title):
    """The rows (lists of cells) of the first table under '## title'."""
    return md_tables(md, title)[0][2:]


SECTIONS = ["envelope", "loop", "paper_field", "integrators", "decisions", "calibration", "contact", "boundary",
            "margins", "fire_error", "capture_radii", "speed_noise", "net_design"]
PYTHON_SECTIONS = {"speed_noise", "net_design"}  # they import the build's netcatch package


def test_report_quick(tmp_path):
    out = tmp_path / "rep"
    build = Path(netcatch_bin()).resolve().parent.parent
    tests = build / "test" / "unit"  # the same build's test programs
    # A tree configured without the Python module (NETCATCH_BUILD_PYTHON=OFF, e.g. the sanitizer
    # tree) runs every other section; report.py refuses the Python ones there (test_report_bad_arguments).
    has_py = (build / "bindings" / "netcatch" / "__init__.py").is_file()
    sections = [x for x in SECTIONS if has_py or x not in PYTHON_SECTIONS]
    r = report("--quick", "--bin", netcatch_bin(), "--tests", tests, "--out", out, "--only", ",".join(sections))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    md = (out / "report.md").read_text()
    rep = json.loads((out / "report.json").read_text())
    assert md.startswith("# netcatch report (quick")
    assert f"{os.cpu_count()} cores" in md and "load before" in md
    assert rep["quick"] is True and rep["failed_commands"] == []
    assert list(rep["sections"]) == sections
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

    check_study_sections(out, md, has_py)


def captured_radius(points):
    """Independent of report.py's: walk outward from the aim point while every shot is captured."""
    r = None
    for off, outcome in sorted(points):
        if outcome != "captured":
            break
        r = off
    return r


def check_study_sections(out, md, has_py=True):
    """The sections of the issue 9-11 studies: each figure as its own command wrote it."""
    # contact: one row per benchmarked variant, each case's ratio to the free shot as bench shoot's JSON has it
    b = json.loads((out / "contact" / "bench_shoot.json").read_text())
    cost, query = md_tables(md, "Shots at a target: the cost of contact")
    cases = cost[0][1:]
    assert cases == list(dict.fromkeys(c["case"] for c in b["cases"]))
    by = {(c["variant"], c["case"]): c["ratio_cpu"] for c in b["cases"]}
    assert [r[0] for r in cost[2:]] == list(dict.fromkeys(c["variant"] for c in b["cases"]))
    for r in cost[2:]:
        for cell, case in zip(r[1:], cases):
            assert float(cell.rstrip("x")) == pytest.approx(by[(r[0], case)], abs=5e-3), (r[0], case)
    assert [r[0] for r in query[2:]] == [x["variant"] for x in b["query"]]
    assert [float(r[1]) for r in query[2:]] == pytest.approx([x["us_per_query"] for x in b["query"]], abs=0.05)

    # boundary: A's and B's precision / recall / MCC per variant, as their summary.json have them
    rows = md_table(md, "The sheet test: the boundary-focused draw")
    sums = {n: json.loads((out / "boundary" / f"validate_{n}" / "summary.json").read_text()) for n in "AB"}
    assert sums["A"]["draws"] == sums["B"]["draws"] == 6 and sums["A"]["distribution"]["name"] == "boundary"
    grids = {n: json.loads((out / "boundary" / f"{n}.json").read_text())["axis_order"] for n in "AB"}
    assert len(grids["A"]) == 4 and len(grids["B"]) == 5, f"A is the default grid and B the loop's: {grids}"
    scans = [r for r in rows if r[0].endswith("(scan)")]
    for r in rows:
        if r in scans:
            continue
        key = r[0].split(": ")[1] if r[0].startswith("no skill") else r[0].split()[0]
        for n, cells in (("A", r[1:4]), ("B", r[4:7])):
            s = sums[n]["no_skill"][key] if r[0].startswith("no skill") else sums[n]["variants"][key]["skill"]
            for cell, k in zip(cells, ("precision", "recall", "mcc")):
                assert cell == "-" if s[k] is None else float(cell.split()[0]) == pytest.approx(s[k], abs=5e-3), (r, n, k)
    assert [r[0].split()[0] for r in rows if r not in scans and not r[0].startswith("no skill")] == [
        "static", "tof_corners", "tof", "tof_refit_by_time", "rim", "rim_refit", "sheet", "sheet_refit"]
    assert [r[0] for r in scans] == ["rim 0 m (scan)", "rim 0.2 m (scan)", "sheet 0 m (scan)", "sheet 0.1 m (scan)"]
    for r in scans:
        test, m = r[0].split()[0], float(r[0].split()[1])
        for n, cells in (("A", r[1:4]), ("B", r[4:7])):
            x = next(x for x in sums[n][f"{test}_margin_scan"] if x[f"{test}_margin"] == pytest.approx(m))
            for c, k in zip(cells, ("precision", "recall", "mcc")):
                assert c == "-" if x[k] is None else float(c) == pytest.approx(x[k], abs=5e-3), (r, n, k)

    # margins: each batch's counts; the pooled row is the sum of its two batches
    rows = md_table(md, "The loop's margin from the estimate's error")
    bs = {i: json.loads((out / "margins" / f"batch{i}" / "summary.json").read_text()) for i in (5, 7, 8)}
    assert len(rows) == 4
    for r, i in zip(rows, (5, 7, 8)):
        s = bs[i]
        seeds = [t["seed"] for t in s["per_trial"]]
        assert r[0].endswith(f"(seeds {min(seeds)}-{max(seeds)}), {'0.20' if i == 8 else '0.55'}")
        assert r[1].startswith(f"{s['captures']} / {s['valid_trials']} = ")
        assert r[3].startswith(f"{s['shots']['captured']} / {s['shots']['scored']} = ")
        cfg = (out / "margins" / f"batch{i}" / "config.resolved.yaml").read_text()
        assert f"rim_margin: {0.2 if i == 8 else 0.55}" in cfg and "test: rim" in cfg
    assert rows[3][0].endswith("0.55 (both)")
    k = bs[5]["captures"] + bs[7]["captures"]
    n = bs[5]["valid_trials"] + bs[7]["valid_trials"]
    assert rows[3][1].startswith(f"{k} / {n} = ")

    # fire_error: one row per run set and the pooled row, fires counted as the study's fires.csv has them
    rows = md_table(md, "The estimate's error at the fires")
    s = json.loads((out / "fire_error" / "study" / "summary.json").read_text())
    with open(out / "fire_error" / "study" / "fires.csv") as fh:
        fires = list(csv.DictReader(fh))
    assert [int(r[1]) for r in rows] == [g["fires"] for g in s["groups"].values()] + [len(fires)]
    assert rows[-1][0] == "pooled" and float(rows[-1][5].split()[0]) == pytest.approx(
        s["pooled"]["lateral_at_crossing_m"]["median"], abs=5e-4)

    # capture_radii: the radii recomputed from the maps' own map.csv
    rows = md_table(md, "What the default net does to captures: capture radii")
    assert [r[0] for r in rows] == ["default (air, 250 g, nylon damping)", "`drag_free.yaml` (the former default)"]
    for r, stem in zip(rows, ("shoot_default", "shoot_drag_free")):
        with open(out / "capture_radii" / f"{stem}_5m_y" / "map.csv") as fh:
            y = [(float(x["offset_m"]), x["outcome"]) for x in csv.DictReader(fh)]
        with open(out / "capture_radii" / f"{stem}_5m_z" / "map.csv") as fh:
            z = [(float(x["height_m"]), x["outcome"]) for x in csv.DictReader(fh)]
        want = [captured_radius(y), captured_radius([(h, o) for h, o in z if h >= 0]),
                captured_radius([(-h, o) for h, o in z if h <= 0])]
        w = yaml.safe_load((out / "capture_radii" / f"{stem}_5m_y" / "config.resolved.yaml").read_text())
        assert r[1] == f"{w['contact']['frequency']:g} (default)", r
        got = [c.strip().split()[-1] for c in r[2].removesuffix(" m").split("/")]
        assert [None if g == "none" else float(g) for g in got] == pytest.approx(want), (r, want)

    if not has_py:
        assert "## Python:" not in md
        return
    # speed_noise: every cell as the sweep's points.parquet has it
    import pandas as pd
    pts = pd.read_parquet(out / "speed_noise" / "study" / "points.parquet")
    rows = md_table(md, "Python: capture rate against target speed and bearing noise")
    speeds = sorted(pts["target.speed"].unique())
    assert len(rows) == pts["sensing.noise_sigma"].nunique() and len(rows[0]) == 1 + len(speeds)
    for r in rows:
        for cell, v in zip(r[1:], speeds):
            p = pts[(pts["sensing.noise_sigma"] == float(r[0])) & (pts["target.speed"] == v)].iloc[0]
            assert float(cell.split()[0]) == pytest.approx(p["capture_rate"], abs=5e-3)

    # net_design: the designs in the study's ranking, the default net marked
    rows = md_table(md, "Python: net designs ranked")
    with open(out / "net_design" / "study" / "designs.csv") as fh:
        designs = list(csv.DictReader(fh))
    assert [r[0].split()[0] for r in rows] == [d["design"] for d in designs[:len(rows)]]
    assert sum("(the default net)" in r[0] for r in rows) == 1
    for r, d in zip(rows, designs):
        assert r[6].startswith(f"{int(float(d['captures']))} / {int(float(d['valid']))} = ")
        assert float(r[5]) == pytest.approx(float(d["r5_m"]), abs=5e-3)


@pytest.mark.parametrize("args,word", [
    (["--only", "bogus"], "--only"),
    (["--jobs", "0"], "--jobs"),
    (["--bin", "/nonexistent/netcatch"], "--bin"),
    (["--only", "net_design", "--pythonpath", "/nonexistent"], "--pythonpath"),
], ids=["only", "jobs", "bin", "pythonpath"])
def test_report_bad_arguments(tmp_path, args, word):
    a = list(args)
    if "--bin" not in a:
        a += ["--bin", netcatch_bin()]
    r = report(*a, "--out", tmp_path / "rep", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert word in r.stderr
    assert list(tmp_path.iterdir()) == [], "bad arguments must write nothing"
