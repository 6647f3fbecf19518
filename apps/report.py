#!/usr/bin/env python3
"""Regenerate the README's measured tables from the commands that measure them, in one go.

    python3 apps/report.py --out DIR [--bin build/apps/netcatch] [--quick] [--only NAME,...] [--jobs J]

Each section runs the `netcatch` commands behind one README table, reads their JSON outputs and
prints the table in the README's layout (markdown), with the command lines and the time taken.
DIR/report.md holds the whole report, DIR/report.json the figures, and DIR/<section>/ every command's
own output folder (reproducible: each has its config.resolved.yaml and seed).

Sections (README heading -> what runs; the full size is the README's, --quick a smoke size for CI):
    envelope    "The flying envelope": envelope validate, seed 3, 2,000 draws (quick: 20, no twins)
    loop        "Where the loop decides", the loop table: 4 batches of 100 trials (quick: 1)
    paper_field "The cooperative pursuit loop": paper_field, static vs time_of_flight, 100 trials (quick: 2)
    integrators "Integrators and performance": bench net (quick: --quick, 3 methods, 10 s limit)
    decisions   "Where the loop decides", the decision-state table: paper_field and pursuit_default batches
                of 20 trials logging their decision states, then envelope validate --from-runs on 300 of
                them, seed 5, the loop's table (quick: 1 trial each, 6 states, no twins)
    calibration "Calibrating the launch to a measured shot": the recovery table, from the validation
                program that makes the synthetic films and fits them (calibrate_validation_test in
                --tests, default build/test/unit; quick: its two-parameter fit only)
    contact     "Shots at a target", the cost of contact (issue 11): bench shoot, every variant and case
                as a ratio to the free shot, and the whole-net query (quick: bench shoot --quick)
    boundary    "The sheet test" (issue 10): tables A (default grid with rim and sheet) and B (the loop's
                grid) built, then envelope validate on 500 boundary-focused draws each, seed 3, no twins
                (quick: 6 draws each)
    margins     "The loop's margin from the estimate's error" (issue 10): paper_field / pursuit_default with
                the rim test on the loop table at margins 0.20-0.55 m, 11 batches of 100 trials and the
                two pooled 200-trial rows (quick: 3 batches of 1 trial, one pooled row)
    fire_error  the estimate's error at the fires (issue 10): apps/study_fire_error.py on 3 x 40 runs
                (quick: 3 x 2 runs)
    capture_radii "What it does to captures" (issue 9 D7): shoot map crosses (sideways, up, down, 0.15 m
                steps to 0.9 m) at 3, 5 and 8 m for the default (air) and the drag-free nets, at the default
                contact and at 10000 / 40000 rad/s, its convergence rows (quick: 5 m, 0.3 m, default only)
    speed_noise, net_design  the two Dask studies of "Python" (apps/study_speed_noise.py, 3,000 trials;
                apps/study_net_design.py, 81 designs x 50 trials; quick: their --small size, serially);
                they import the build's netcatch package (--pythonpath)

The machine (CPU, cores, load before and after) and the wall and CPU time of every section are
printed and recorded: timings are only comparable at a like load. Exit 0 when every command ran
(exit 0, or 3 for a batch with failed trials, which the table then shows), 1 otherwise, 2 for bad
arguments. The full size of every section is the README's: all of them take hours on 2 cores (the
net design study alone ~1 h, margins ~1 h); run the ones you need with --only. Tables of the README
left to their own commands: the thread-material figures of "Thread material" (prose), the
former default contact's table of "What it does to captures" (5000 rad/s, majorities of 7 twins of
apps/study_flips.py), the convergence counts over the 81 points and the 243-shot goal map, and the
integrator table's historical rows.
"""

import argparse
import csv
import json
import os
import platform
import re
import resource
import shlex
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent


def machine():
    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"host": platform.node(), "system": platform.platform(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version()}


def load():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class Runner:
    def __init__(self, binary, out, log, pythonpath=""):
        self.bin, self.out, self.log, self.failed, self.pythonpath = binary, out, log, [], pythonpath

    def nc(self, *args, ok=(0,)):
        """Runs netcatch with args; returns the exit code (recording a failure when not in ok)."""
        argv = [self.bin, *map(str, args)]
        self.log(f"    $ {shlex.join(['netcatch', *argv[1:]])}")
        r = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
        if r.returncode not in ok:
            self.failed.append((argv, r.returncode, r.stderr.strip()[-2000:]))
            self.log(f"      exit {r.returncode}: {r.stderr.strip()[-500:]}")
        return r.returncode

    def py(self, script, *args):
        """Runs one of apps/' Python scripts with this build's module (--pythonpath); returns the exit code."""
        argv = [sys.executable, str(REPO / "apps" / script), *map(str, args)]
        self.log(f"    $ {shlex.join(['python3', 'apps/' + script, *argv[2:]])}")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [self.pythonpath] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])),
            NETCATCH_CLI=self.bin)
        r = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           env=env)
        (self.out / f"{Path(script).stem}.log").write_text(r.stdout + r.stderr)
        if r.returncode != 0:
            self.failed.append((argv, r.returncode, (r.stdout + r.stderr).strip()[-2000:]))
            self.log(f"      exit {r.returncode}: {(r.stdout + r.stderr).strip()[-500:]}")
        return r.returncode

    def exe(self, argv):
        """Runs a program of the build (not netcatch); returns (exit code, stdout)."""
        argv = list(map(str, argv))
        self.log(f"    $ {shlex.join(argv)}")
        r = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            self.failed.append((argv, r.returncode, (r.stdout + r.stderr).strip()[-2000:]))
            self.log(f"      exit {r.returncode}: {(r.stdout + r.stderr).strip()[-500:]}")
        return r.returncode, r.stdout


def ci(lo, hi, pct=False):
    f = (lambda x: f"{100 * x:.1f}") if pct else (lambda x: f"{x:.2f}")
    return f"[{f(lo)}, {f(hi)}]"


def skill_cell(k, sk):
    """A skill figure of summary.json (precision, recall, mcc, ...) with its 95 % interval, '-' when undefined."""
    x, lo_hi = sk.get(k), sk.get(f"{k}_ci") or [None, None]
    if x is None:
        return "-"
    return f"{x:.2f}" + ("" if None in lo_hi else f" {ci(*lo_hi)}")


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return out


# ------------------------------------------------------------------------------------------------
def section_envelope(run, d, quick):
    draws = 20 if quick else 2000
    out = d / "validate"
    lines, fig = [], {}
    # quick: without the perturbed twins (the table does not show the truth's floor; a twin doubles
    # every truth shot, and a contact shot at contact.frequency 20000 costs ~3x one at 5000).
    twin = ["--set", "validation.twin=false"] if quick else []
    if run.nc("envelope", "validate", "--set", "seed=3", "--set", f"validation.draws={draws}", *twin, "--quiet",
              "--out", out) != 0:
        return lines, fig
    s = json.loads((out / "summary.json").read_text())
    v = s["variants"]
    names = [("static", "static (the paper's A \\ B)"), ("tof_corners", "time of flight, corner quadrilateral"),
             ("tof", f"time of flight, capture fraction {v['tof']['capture_fraction']:g}")]
    rows = []
    for key, label in names:
        x = v[key]
        rows.append([label, f"{x['accuracy']:.4f}", f"{x['false_fire_rate']:.4f}",
                     f"{x['missed_opportunity_rate']:.4f}"])
        fig[key] = {k: x[k] for k in ("n", "accuracy", "false_fire_rate", "missed_opportunity_rate")}
    t = s["truth"]
    n = sum(t[k] for k in ("captured", "grazed", "missed", "failed"))
    lines.append(f"Measured ({s['draws']} draws, seed 3; variants scored on their test split where "
                 f"calibrated): the truth captures {100 * t['captured'] / max(1, n):.2f} % of the draws.")
    lines.append("")
    lines += table(["variant", "accuracy", "false fires", "missed opportunities"], rows)
    fig["truth"] = t
    return lines, fig


def table_capture_fraction(name="default"):
    """The capture fraction the shipped table data/envelope/<name>.json decides with (its stored config)."""
    cfg = yaml.safe_load(json.loads((REPO / "data" / "envelope" / f"{name}.json").read_text())["config"])
    return float(cfg["table"]["capture_fraction"])


LOOP_ROWS = [
    (f"pursuit_default, tof {table_capture_fraction():g}, default table", "pursuit_default", []),
    ("pursuit_default, rim 0.2 m, loop table", "pursuit_default",
     ["fire.table=envelope/loop.json", "fire.test=rim"]),
    ("paper_field, rim 0.2 m, loop table", "paper_field", ["fire.table=envelope/loop.json", "fire.test=rim"]),
    ("paper_field, rim 0.45 m, loop table", "paper_field",
     ["fire.table=envelope/loop.json", "fire.test=rim", "fire.rim_margin=0.45"]),
]


def batch(run, out, scenario, sets, trials, jobs):
    args = ["batch", scenario, "--trials", trials, "--jobs", jobs, "--quiet", "--out", out]
    for s in sets:
        args += ["--set", s]
    rc = run.nc(*args, ok=(0, 3))
    if rc not in (0, 3):
        return None
    return json.loads((out / "summary.json").read_text())


def section_loop(run, d, quick, jobs):
    # quick: one trial per batch (the table's layout and figures as each batch wrote them; a trial of
    # pursuit_default / paper_field fires full-net contact shots, the smoke run's largest cost).
    trials = 1 if quick else 100
    rows, fig = [], {}
    for k, (label, scen, sets) in enumerate(LOOP_ROWS):
        s = batch(run, d / f"batch{k}", scen, sets, trials, jobs)
        if s is None:
            continue
        sh = s["shots"]
        share = "-" if sh["capture_share"] is None else f"{sh['capture_share']:.2f} {ci(*sh['capture_share_ci'])}"
        rows.append([label, f"{s['capture_rate']:.2f} {ci(s['ci_low'], s['ci_high'])}", f"{s['mean_shots_fired']:.2f}",
                     share])
        fig[label] = {"trials": s["trials"], "valid": s["valid_trials"], "failed": s["failed_trials"],
                      "capture_rate": s["capture_rate"], "ci": [s["ci_low"], s["ci_high"]],
                      "mean_shots_fired": s["mean_shots_fired"], "shots": sh}
    lines = [f"In the loop ({trials} trials each, full-net verdicts):", ""]
    lines += table(["scenario, decision", "captured trials", "shots per trial", "fired shots that capture"], rows)
    return lines, fig


def section_paper_field(run, d, quick, jobs):
    trials = 2 if quick else 100
    rows, fig = [], {}
    for test, label in (("static", "the paper's static envelope test"),
                        ("time_of_flight", "the calibrated time-of-flight test")):
        t0 = time.monotonic()
        s = batch(run, d / test, "paper_field", [f"fire.test={test}"], trials, jobs)
        wall = time.monotonic() - t0
        if s is None:
            continue
        rows.append([label, f"{100 * s['capture_rate']:.0f} % {ci(s['ci_low'], s['ci_high'], pct=True)}",
                     f"{s['valid_trials']}/{s['trials']}", f"{wall:.1f}"])
        fig[test] = {"capture_rate": s["capture_rate"], "ci": [s["ci_low"], s["ci_high"]], "trials": s["trials"],
                     "valid": s["valid_trials"], "wall_seconds": wall, "jobs": jobs}
    lines = [f"paper_field, full-net verdicts, {trials} trials on {jobs} threads:", ""]
    lines += table(["fire test", "capture rate (95 % Wilson)", "completed trials", "batch wall s"], rows)
    return lines, fig


def section_integrators(run, d, quick):
    j = d / "bench_net.json"
    # quick: three methods (one per family) at a 10 s limit; the full table runs every method at 120 s.
    args = ["bench", "net", "--json", j] + (["--quick", "--timeout", "10", "--only", "explicit-se@1.0", "adams@1e-3",
                                             "bullet@1ms"] if quick else [])
    if run.nc(*args) != 0:
        return [], {}
    b = json.loads(j.read_text())
    rows = []
    for r in b.get("integrators", b.get("methods", [])):
        st = r.get("stats", {})
        mm = lambda x: "" if x is None else f"{1000 * x:.1f} mm"
        wall = f"{r['wall_s']:.3f}" if r.get("status") == "complete" else \
            f"> limit: {r.get('t_reached', 0):.2f} s of flight in {r['wall_s']:.0f} s"
        rows.append([r["label"], wall, f"{st.get('steps', 0):,}", f"{st.get('rhs_evals', 0):,}",
                     mm(r.get("corner_err_window_m")), mm(r.get("corner_err_m"))])
    lines = [f"`netcatch bench net` ({b.get('scenario', '?')}; errors against the reference "
             f"{b.get('reference', {}).get('method', '?')}):", ""]
    w = b.get("reference", {}).get("window_s")
    lines += table(["method", "wall s", "steps", "RHS evals", f"err t <= {w:g} s" if w else "err window",
                    f"err {b.get('duration_s', 0):g} s"], rows)
    return lines, b


def section_decisions(run, d, quick, jobs):
    trials, draws = (1, 6) if quick else (20, 300)
    folders = []
    for scen in ("paper_field", "pursuit_default"):
        out = d / scen
        if run.nc("batch", scen, "--trials", trials, "--jobs", jobs, "--set", "output.decision_states=true", "--quiet",
                  "--out", out, ok=(0, 3)) not in (0, 3):
            return [], {}
        folders.append(out)
    val = d / "validate"
    twin = ["--set", "validation.twin=false"] if quick else []
    if run.nc("envelope", "validate", "--from-runs", *folders, "--set", "validation.table=envelope/loop.json",
              "--set", f"validation.draws={draws}", "--set", "seed=5", *twin, "--no-plots", "--quiet",
              "--out", val) != 0:
        return [], {}
    s = json.loads((val / "summary.json").read_text())

    cell = skill_cell
    rows, fig = [], {}
    for name, v in s["variants"].items():
        sk = v["skill"]
        rows.append([name, cell("precision", sk), cell("recall", sk), cell("mcc", sk)])
        fig[name] = {k: sk.get(k) for k in ("n", "precision", "recall", "mcc", "precision_ci", "recall_ci", "mcc_ci")}
    floor = s.get("truth_floor", {})
    tw = floor.get("twin_as_predictor")
    if tw and tw.get("n"):
        rows.append(["truth's perturbed twin (the floor)", cell("precision", tw), cell("recall", tw), cell("mcc", tw)])
    t = s["truth"]
    n = sum(t.get(k, 0) for k in ("captured", "grazed", "missed", "failed"))
    lines = [f"{s['draws']} loop decision states of paper_field and pursuit_default ({trials} trials each, at the "
             f"scenarios' own decisions), seed 5, full-net truth on the logged path, the loop's table; the truth "
             f"captures {t.get('captured', 0)} of {n}:", ""]
    lines += table(["variant", "precision", "recall", "MCC"], rows)
    fig["truth"] = t
    return lines, fig


# The fits of calibrate_validation_test (test/unit): gtest name -> the README row's label.
CALIBRATION_FITS = {
    "RecoversSpreadAndCornerSpeedOfTheDefaultNet": "spread, corner speed",
    "RecoversTheWholeLaunchWithinItsUncertainty": "spread, corner speed, knot speed",
    "RecoversTheWholeLaunchToTheGoalWithTheNettingCentre":
        "the same, with the netting centre read at the 8 corner times (1 cm)",
    "RecoversTheDragCoefficientWithTheLaunch": "spread, corner speed, drag (air)",
}
PARAM_LINE = re.compile(r"^\s+(\S+)\s+true\s+(\S+)\s+start\s+(\S+)\s+fitted\s+(\S+)\s+error\s+(\S+)\s+"
                        r"\((\S+) %\)\s+sigma\s+(\S+)")
FIT_LINE = re.compile(r"^\s+chi\^2 (\S+) -> (\S+), (\d+) shots")
UNITS = {"launch.spread_angle_deg": "deg", "launch.corner_speed": "m/s", "launch.speed": "m/s",
         "net.drag_coefficient": ""}


def parse_calibration(text):
    """The fits printed by calibrate_validation_test: {test: {"params": [...], "chi2", "shots", "passed"}}."""
    fits, cur = {}, None
    for line in text.splitlines():
        m = re.match(r"^\[ RUN +\] Calibrate\.(\w+)", line)
        if m:
            cur = fits.setdefault(m.group(1), {"params": [], "passed": False})
            continue
        if cur is None:
            continue
        m = PARAM_LINE.match(line)
        if m:
            key, true, start, fitted, err, pct, sigma = m.groups()
            cur["params"].append({"key": key, "true": float(true), "start": float(start), "fitted": float(fitted),
                                  "error": float(err), "error_pct": float(pct), "sigma": float(sigma)})
            continue
        m = FIT_LINE.match(line)
        if m:
            cur.update(chi2_start=float(m.group(1)), chi2=float(m.group(2)), shots=int(m.group(3)))
            continue
        if re.match(r"^\[ +OK +\] Calibrate\.", line):
            cur["passed"] = True
    return fits


def section_calibration(run, d, quick, tests):
    exe = Path(tests) / "calibrate_validation_test"
    if not (exe.is_file() and os.access(exe, os.X_OK)):
        run.failed.append(([str(exe)], None, "not built (cmake -DNETCATCH_BUILD_TESTS=ON; bootstrap's release tree builds it)"))
        run.log(f"      {exe}: not built")
        return [], {}
    names = ["RecoversSpreadAndCornerSpeedOfTheDefaultNet"] if quick else list(CALIBRATION_FITS)
    rc, out = run.exe([exe, "--gtest_filter=" + ":".join(f"Calibrate.{n}" for n in names)])
    (d / "calibrate_validation_test.txt").write_text(out)
    fits = parse_calibration(out)
    rows = []
    for n in names:
        f = fits.get(n)
        if not f or not f["params"]:
            continue
        def fmt(x, key, digits=4):
            u = UNITS.get(key, "")
            return f"{x:.{digits}g}" + (f" {u}" if u else "")
        truth = ", ".join(fmt(p["true"], p["key"]) for p in f["params"])
        fitted = ", ".join(
            f"{fmt(p['fitted'], p['key'], 5)} ("
            + (f"{p['error']:+.2f}" if p["key"] == "launch.spread_angle_deg" else f"{p['error_pct']:+.2f} %")
            + f", {p['sigma']:.2g})" for p in f["params"])
        rows.append([CALIBRATION_FITS[n], truth, fitted, f.get("shots", "?"), "passed" if f["passed"] else "FAILED"])
    lines = ["Synthetic films of the default net fitted from the default launch (calibrate_validation_test; "
             "error: deg for the spread, % for the others; 1-sigma after it):", ""]
    lines += table(["free", "truth", "fitted (error, reported 1-sigma)", "shots", "its test"], rows)
    return lines, fits


def wilson(k, n, z=1.959963984540054):
    """The 95 % Wilson score interval of k successes in n (batch summaries use the same)."""
    if n == 0:
        return None, None
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / d
    return max(0.0, c - h), min(1.0, c + h)


def frac(k, n, digits=3):
    """'k / n = share [lo, hi]' with the Wilson interval, the README's layout."""
    if n == 0:
        return "-"
    lo, hi = wilson(k, n)
    return f"{k} / {n} = {k / n:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


# ------------------------------------------------------------------------------------------------
# Issue 11: the cost of contact (README "Shots at a target", its cost figures).
def section_contact(run, d, quick):
    j = d / "bench_shoot.json"
    if run.nc("bench", "shoot", "--json", j, *(["--quick"] if quick else [])) != 0:
        return [], {}
    b = json.loads(j.read_text())
    cases = list(dict.fromkeys(c["case"] for c in b["cases"]))
    variants = list(dict.fromkeys(c["variant"] for c in b["cases"]))
    by = {(c["variant"], c["case"]): c for c in b["cases"]}
    rows = []
    for v in variants:
        rows.append([v] + [f"{by[(v, c)]['ratio_cpu']:.2f}x" if (v, c) in by else "-" for c in cases])
    free = b["free_shot"]
    lines = [f"`netcatch bench shoot` ({b['repetitions']} repetition(s); load {b['load_average_before']} before, "
             f"{b['load_average_after']} after): CPU per simulated second as a ratio to the free shot of the same "
             f"net ({free['cpu_per_simulated_s']:.4f} s CPU, {free['wall_per_simulated_s']:.4f} s wall per simulated s):",
             ""]
    lines += table(["variant"] + cases, rows)
    q = b.get("query", [])
    if q:
        lines += ["", f"Contact query near the target (whole net, {q[0]['states']} recorded states of the centred "
                      "capture):", ""]
        lines += table(["variant", "us per query", "primitives past the broad phase", "contacts", "field samples"],
                       [[x["variant"], f"{x['us_per_query']:.1f}", f"{x['broad_phase_candidates']:.1f}",
                         f"{x['contacts']:.1f}", f"{x['field_samples']:.0f}"] for x in q])
    return lines, b


# Issue 10: the boundary-focused draw on the two rim tables (README "The sheet test" table).
BOUNDARY_VARIANTS = [("static", "static"), ("tof_corners", "tof_corners (corner quadrilateral)"),
                     ("tof", "tof (the table's fraction)"), ("tof_refit_by_time", "tof_refit_by_time (test half)"),
                     ("rim", "rim (the table's margin)"), ("rim_refit", "rim_refit (test half)"),
                     ("sheet", "sheet (the table's margin)"), ("sheet_refit", "sheet_refit (test half)")]
BOUNDARY_SCANS = [("rim_margin_scan", "rim_margin", (0.0, 0.2)), ("sheet_margin_scan", "sheet_margin", (0.0, 0.1))]


def section_boundary(run, d, quick):
    draws = 6 if quick else 500
    tables = {"A": ([], d / "A.json"), "B": ([str(REPO / "data" / "scenarios" / "envelope_loop.yaml")], d / "B.json")}
    sums = {}
    for name, (cfg, path) in tables.items():
        rim = ["--set", "table.rim_angles=16"] if name == "A" else []
        # --quick: one node of each grid (the shooter at rest, no wind): the section's plumbing, not its figures
        # (the full tables take ~30 s of CPU each for the default net in air).
        grid = [x for k in ("shooter_vx", "shooter_vy", "shooter_vz", "wind_x") for x in ("--set", f"table.{k}=[0]")]
        if run.nc("envelope", "build", *cfg, *rim, *(grid if quick else []), "--set", "table.rim_margin=0.05",
                  "--quiet", "--out", path) != 0:
            return [], {}
        out = d / f"validate_{name}"
        if run.nc("envelope", "validate", "--no-plots", "--quiet", "--out", out, "--set", "seed=3", "--set",
                  f"validation.draws={draws}", "--set", "validation.twin=false", "--set",
                  "validation.distribution=boundary", "--set", "validation.boundary_time_min=1", "--set",
                  "validation.boundary_time_max=1", "--set", f"validation.table={path}") != 0:
            return [], {}
        sums[name] = json.loads((out / "summary.json").read_text())

    def cells(sk):
        return [skill_cell(k, sk) for k in ("precision", "recall", "mcc")]

    rows, fig = [], {}
    for key, label in BOUNDARY_VARIANTS:
        rows.append([label] + [c for n in tables for c in cells(sums[n]["variants"][key]["skill"])])
        fig[key] = {n: {k: sums[n]["variants"][key]["skill"].get(k) for k in ("precision", "recall", "mcc", "mcc_ci", "n")}
                    for n in tables}
    for scan, key, margins in BOUNDARY_SCANS:
        for m in margins:
            got = {n: next((x for x in sums[n][scan] if abs(x[key] - m) < 1e-9), None) for n in tables}
            if None in got.values():
                continue
            rows.append([f"{key.split('_')[0]} {m:g} m (scan)"] + [
                "-" if got[n][k] is None else f"{got[n][k]:.2f}" for n in tables for k in ("precision", "recall", "mcc")])
    for rule in ("always", "never", "random"):
        rows.append([f"no skill: {rule}"] + [c for n in tables for c in cells(sums[n]["no_skill"][rule])])
        fig[f"no_skill_{rule}"] = {n: sums[n]["no_skill"][rule].get("mcc") for n in tables}
    truth = {n: sums[n]["truth"] for n in tables}
    lines = [f"Boundary-focused draw, {draws} draws, seed 3, no twins, crossings in [t_open, t_close]; **A** the default "
             "grid rebuilt with the rim and sheet (`table.rim_angles=16`, margin 0.05 m), **B** the loop's grid "
             "(envelope_loop.yaml, margin 0.05 m). Truth: " + ", ".join(
                 f"{n} {t.get('captured', 0)} captured / {t.get('grazed', 0)} grazed / {t.get('missed', 0)} missed"
                 for n, t in truth.items()) + ":", ""]
    lines += table(["variant", "A: precision", "recall", "MCC", "B: precision", "recall", "MCC"], rows)
    fig["truth"] = truth
    fig["table_hash"] = {n: sums[n]["table_hash"] for n in tables}
    return lines, fig


# Issue 10: the loop's rim margin from the estimate's error (README "The loop's margin" table).
MARGIN_ROWS = [  # (scenario, first seed or None for the scenario's own, fire.rim_margin)
    ("paper_field", None, 0.20), ("paper_field", None, 0.30), ("paper_field", None, 0.40), ("paper_field", None, 0.45),
    ("paper_field", None, 0.50), ("paper_field", None, 0.55), ("paper_field", 1100, 0.50), ("paper_field", 1100, 0.55),
    ("pursuit_default", None, 0.20), ("pursuit_default", None, 0.30), ("pursuit_default", None, 0.40),
]
MARGIN_POOLS = [(4, 6), (5, 7)]  # paper_field at 0.50 and 0.55 over both seed ranges (the air net's: README)


def section_margins(run, d, quick, jobs):
    trials = 1 if quick else 100
    picked = [5, 7, 8] if quick else range(len(MARGIN_ROWS))
    sums, rows = {}, []

    def row(ss, m):
        seeds = [t["seed"] for s in ss for t in s["per_trial"]]
        label = f"{ss[0]['scenario']} (seeds {min(seeds)}-{max(seeds)}), {m:.2f}" + (" (both)" if len(ss) > 1 else "")
        n = sum(s["valid_trials"] for s in ss)
        k = sum(s["captures"] for s in ss)
        fired = sum(s["mean_shots_fired"] * s["valid_trials"] for s in ss)
        sc = sum(s["shots"]["scored"] for s in ss)
        sk = sum(s["shots"]["captured"] for s in ss)
        tcap = [t["t_capture"] for s in ss for t in s["per_trial"] if t.get("t_capture") is not None]
        return [label, frac(k, n), f"{fired / max(1, n):.2f}",
                frac(sk, sc), f"{sum(tcap) / len(tcap):.1f} s" if tcap else "-"]

    for i in picked:
        scen, seed, m = MARGIN_ROWS[i]
        sets = ["fire.table=envelope/loop.json", "fire.test=rim", f"fire.rim_margin={m:g}"]
        args = ["batch", scen, "--trials", trials, "--jobs", jobs, "--quiet", "--out", d / f"batch{i}"]
        if seed is not None:
            args += ["--seed", seed]
        for s in sets:
            args += ["--set", s]
        if run.nc(*args, ok=(0, 3)) not in (0, 3):
            continue
        sums[i] = dict(json.loads((d / f"batch{i}" / "summary.json").read_text()), scenario=scen)
        rows.append(row([sums[i]], m))
    for a, b in MARGIN_POOLS:
        if a in sums and b in sums:
            rows.append(row([sums[a], sums[b]], MARGIN_ROWS[a][2]))
    lines = [f"`fire.test=rim`, `fire.table=envelope/loop.json`, {trials} trials per batch, full-net verdicts "
             f"(`netcatch batch SCENARIO --trials {trials} [--seed S] --set fire.rim_margin=M ...`):", ""]
    lines += table(["scenario, fire.rim_margin (m)", "captured trials", "shots per trial", "fired shots that capture",
                    "mean time to capture"], rows)
    return lines, {f"batch{i}": {k: s[k] for k in ("trials", "valid_trials", "captures", "capture_rate",
                                                        "mean_shots_fired", "shots", "mean_time_to_capture")}
                   for i, s in sums.items()}


# Issue 10: the estimate's error at the fires (README table of apps/study_fire_error.py).
FIRE_ERROR_RUNS = [("pf_static", "paper_field, static", "paper_field", (5000, 5039), ""),
                   ("pf_rim", "paper_field, rim 0.2 m, loop table", "paper_field", (5000, 5039),
                    "fire.table=envelope/loop.json,fire.test=rim"),
                   ("pd_tof", f"pursuit_default, tof {table_capture_fraction():g}", "pursuit_default", (6000, 6039), "")]


def section_fire_error(run, d, quick, jobs):
    runs = []
    for tag, _, scen, (a, b), sets in FIRE_ERROR_RUNS:
        b = a + 1 if quick else b
        runs.append(f"{tag}={scen}:{a}-{b}" + (f":{sets}" if sets else ""))
    out = d / "study"
    if run.py("study_fire_error.py", "--out", out, "--jobs", jobs, "--cli", run.bin, "--runs", *runs) != 0:
        return [], {}
    s = json.loads((out / "summary.json").read_text())
    q = lambda g, k, *w: " / ".join(f"{g[k][x]:.3f}" if k.endswith("_m") else f"{g[k][x]:.2f}" for x in w)
    rows = []
    labels = {tag: label for tag, label, *_ in FIRE_ERROR_RUNS}
    for tag, g in list(s["groups"].items()) + [("pooled", s["pooled"])]:
        rows.append([labels.get(tag, tag), g["fires"], q(g, "along_abs_m", "median", "q90") + " m",
                     q(g, "across_m", "median", "q90", "q99") + " m",
                     q(g, "velocity_across_mps", "median", "q90") + " m/s",
                     q(g, "lateral_at_crossing_m", "median", "q90", "q99") + " m"])
    tc = s["tc_fit"]
    lines = [f"`apps/study_fire_error.py` ({', '.join(runs)}): the estimate at every fire against the truth, in the "
             f"shooter frame; t_c = {tc['a_s']:.3f} + {tc['b_s_per_m']:.4f} x_S (s, m; {tc['shots']} shots that "
             f"touched); check against the C++ decision {s['max_check_m']:.1e} m:", ""]
    lines += table(["fires (scenario, decision)", "n", "along x_S, abs: median / 90th",
                    "across, \\|(y, z)\\|: median / 90th / 99th", "velocity across: median / 90th",
                    "across where the net's plane passes: median / 90th / 99th"], rows)
    lines += ["", "Candidate margins: " + ", ".join(f"{k} {v:.3f} m" for k, v in s["candidates_m"].items())]
    return lines, s


# Issue 9 D7: the radius round the gun axis within which a hovering Mavic is captured (README crosses).
# Since 2026-12-25 the default net is the physical one (air, 250 g, nylon damping; the named set air_250g.yaml
# until then) and the drag-free net (the default until then) is the named set drag_free.yaml: the "after" and
# the "before" of the default switch.
RADII_NETS = [("default (air, 250 g, nylon damping)", "shoot_default.yaml"),
              ("`drag_free.yaml` (the former default)", "shoot_drag_free.yaml")]


def cross_radius(points):
    """points: [(|offset|, outcome)] along one direction from the aim point. The largest offset up to which
    every point is captured ('none' if the aim point is not), '>=' when the grid's last point is captured."""
    pts = sorted((abs(o), c) for o, c in points)
    if not pts or pts[0][0] > 1e-9 or pts[0][1] != "captured":
        return "none", None
    r = 0.0
    for off, outcome in pts:
        if outcome != "captured":
            return f"{r:.2f}", r
        r = off
    return f">= {r:.2f}", r


def section_capture_radii(run, d, quick, jobs):
    ranges = [5.0] if quick else [3.0, 5.0, 8.0]
    off, hgt = ("0:0.3:3", "-0.15:0.15:3") if quick else ("0:0.9:7", "-0.9:0.9:13")
    # contact.frequency (rad/s): the default (the scenarios' own) and, at full size, the convergence rows
    contacts = [None] if quick else [10000, None, 40000]
    rows, fig = [], {}
    for label, cfg in RADII_NETS:
        for w in contacts:
            cells, key = [], f"{label}, contact {w or 'default'}"
            fig[key] = {}
            for r in ranges:
                got = {}
                for kind, grid in (("y", ["--offset", off]), ("z", ["--offset", "0", "--height", hgt])):
                    out = d / f"{Path(cfg).stem}{f'_w{w}' if w else ''}_{r:g}m_{kind}"
                    if run.nc("shoot", "map", REPO / "data" / "scenarios" / cfg, "--range", f"{r:g}", *grid,
                              *(["--set", f"contact.frequency={w}"] if w else []), "--jobs", jobs, "--no-plots",
                              "--quiet", "--out", out) != 0:
                        return [], {}
                    with open(out / "map.csv", newline="") as fh:
                        got[kind] = [(float(x["offset_m"]), float(x["height_m"]), x["outcome"])
                                     for x in csv.DictReader(fh)]
                    if w is None:
                        w_cfg = yaml.safe_load((out / "config.resolved.yaml").read_text())["contact"]["frequency"]
                y = cross_radius([(o, c) for o, h, c in got["y"] if abs(h) < 1e-9])
                up = cross_radius([(h, c) for o, h, c in got["z"] if h >= -1e-9])
                down = cross_radius([(-h, c) for o, h, c in got["z"] if h <= 1e-9])
                cells.append(f"{y[0]} / {up[0]} / {down[0]} m")
                fig[key][f"{r:g}"] = {"y": y[1], "up": up[1], "down": down[1]}
            rows.append([label, f"{w:g}" if w else f"{w_cfg:g} (default)"] + cells)
    lines = [f"`netcatch shoot map` at a hovering Mavic where the net's centre passes at {', '.join(f'{r:g}' for r in ranges)} "
             f"m, moved sideways (offset {off}) and up / down (height {hgt}), single shots; the radius is the largest "
             "offset up to which every point is captured (none: the aim point is not; >=: the grid's last point is):", ""]
    lines += table(["net", "contact (rad/s)"] + [f"{r:g} m (y / up / down)" for r in ranges], rows)
    return lines, fig


# The issue-12 studies on Dask (README "Python"): their own scripts, read back from their tables.
def read_points(folder):
    import pandas as pd
    return pd.read_parquet(folder / "points.parquet")


def section_speed_noise(run, d, quick, jobs):
    out = d / "study"
    args = ["--out", out, "--workers", jobs] + (["--small", "--client", "serial"] if quick else [])
    if run.py("study_speed_noise.py", *args) != 0:
        return [], {}
    pts = read_points(out)
    speeds = sorted(pts["target.speed"].unique())
    noises = sorted(pts["sensing.noise_sigma"].unique())
    cell = {(r["sensing.noise_sigma"], r["target.speed"]): r for _, r in pts.iterrows()}
    rows = [[f"{n:g}"] + [f"{cell[(n, v)]['capture_rate']:.2f} {ci(cell[(n, v)]['ci_low'], cell[(n, v)]['ci_high'])}"
                          for v in speeds] for n in noises]
    n_trials = int(pts["valid"].max()) if len(pts) else 0
    lines = [f"`apps/study_speed_noise.py` ({len(pts)} points, up to {n_trials} trials each): capture rate [Wilson 95 %] "
             "in paper_field (fire.test = static, full-net verdicts; the filter assumes 0.01 rad):", ""]
    lines += table(["noise_sigma (rad) \\ target.speed (m/s)"] + [f"{v:g}" for v in speeds], rows)
    return lines, {f"{n:g}/{v:g}": {"captures": int(cell[(n, v)]["captures"]), "valid": int(cell[(n, v)]["valid"])}
                   for n in noises for v in speeds}


DEFAULT_DESIGN = {"net.side_length": 2.0, "net.corner_mass": 0.05, "launch.speed": 20.0, "launch.spread_angle_deg": 25.0}


def section_net_design(run, d, quick, jobs):
    out = d / "study"
    args = ["--out", out, "--workers", jobs] + (["--small", "--client", "serial"] if quick else [])
    if run.py("study_net_design.py", *args) != 0:
        return [], {}
    with open(out / "designs.csv", newline="") as fh:
        designs = list(csv.DictReader(fh))  # sorted by capture rate, then r5 (the script's ranking)
    is_default = lambda x: all(abs(float(x[k]) - v) < 1e-9 for k, v in DEFAULT_DESIGN.items())
    shown = designs[:5] + [x for x in designs[5:] if is_default(x)]
    rows = []
    for x in shown:
        k, n = int(float(x["captures"])), int(float(x["valid"]))
        rows.append([x["design"] + (" (the default net)" if is_default(x) else ""), f"{float(x['net.side_length']):g}",
                     f"{float(x['net.corner_mass']):g}", f"{float(x['launch.speed']):g}",
                     f"{float(x['launch.spread_angle_deg']):g}", f"{float(x['r5_m']):.2f}", frac(k, n, 2)])
    lines = [f"`apps/study_net_design.py` ({len(designs)} designs): capture rate [Wilson 95 %] in paper_field "
             "(fire.test = static, fire.table = none: each design's own envelope and full-net verdicts), the best five "
             "and the default net:", ""]
    lines += table(["design", "side (m)", "corner mass (kg)", "launch speed (m/s)", "spread (deg)", "r5 (m)",
                    "capture rate"], rows)
    return lines, {"designs": designs}


SECTIONS = {
    "envelope": ("The flying envelope: lookup tables and validation", section_envelope),
    "loop": ("Where the loop decides: the loop's capture table", section_loop),
    "paper_field": ("The cooperative pursuit loop: paper_field capture rates", section_paper_field),
    "integrators": ("Integrators and performance", section_integrators),
    "decisions": ("Where the loop decides: the decision-state table", section_decisions),
    "calibration": ("Calibrating the launch to a measured shot", section_calibration),
    "contact": ("Shots at a target: the cost of contact", section_contact),
    "boundary": ("The sheet test: the boundary-focused draw", section_boundary),
    "margins": ("The loop's margin from the estimate's error", section_margins),
    "fire_error": ("The estimate's error at the fires", section_fire_error),
    "capture_radii": ("What the default net does to captures: capture radii", section_capture_radii),
    "speed_noise": ("Python: capture rate against target speed and bearing noise", section_speed_noise),
    "net_design": ("Python: net designs ranked", section_net_design),
}

PYTHON_SECTIONS = ("speed_noise", "net_design")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output folder (report.md, report.json, each command's outputs)")
    ap.add_argument("--bin", default=str(REPO / "build" / "apps" / "netcatch"), help="the netcatch program")
    ap.add_argument("--quick", action="store_true", help="smoke sizes (CI): the tables' layout, not their figures")
    ap.add_argument("--only", default="", help="comma-separated sections: " + ", ".join(SECTIONS))
    ap.add_argument("--jobs", type=int, default=2, help="threads of the batches (default 2)")
    ap.add_argument("--tests", default=str(REPO / "build" / "test" / "unit"),
                    help="folder of the build's test programs (the calibration section's calibrate_validation_test)")
    ap.add_argument("--pythonpath", default=None,
                    help="folder holding the build's Python package netcatch (default: <bin>/../../bindings), for the "
                         "sections that run the Python studies (" + ", ".join(PYTHON_SECTIONS) + ")")
    a = ap.parse_args()
    only = [s for s in a.only.split(",") if s] or list(SECTIONS)
    unknown = [s for s in only if s not in SECTIONS]
    if unknown:
        ap.error(f"--only: unknown section(s) {', '.join(unknown)}; expected some of {', '.join(SECTIONS)}")
    if a.jobs < 1:
        ap.error(f"--jobs: {a.jobs} must be >= 1")
    if not (Path(a.bin).is_file() and os.access(a.bin, os.X_OK)):
        ap.error(f"--bin: '{a.bin}' is not an executable file (build it: cmake --build build --target netcatch)")
    pythonpath = a.pythonpath or str(Path(a.bin).resolve().parent.parent / "bindings")
    needs_py = [s for s in only if s in PYTHON_SECTIONS]
    if needs_py and not (Path(pythonpath) / "netcatch" / "__init__.py").is_file():
        ap.error(f"--pythonpath: '{pythonpath}' holds no netcatch package, which the section(s) {', '.join(needs_py)} "
                 "import (build it: cmake -DNETCATCH_BUILD_PYTHON=ON; or leave those sections out with --only)")
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        ap.error(f"--out: '{out}' exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)

    md = []

    def log(line=""):
        print(line, flush=True)

    m = machine()
    size = "quick (smoke sizes: layout only, figures not comparable)" if a.quick else "full (the README's sizes)"
    head = [f"# netcatch report ({size})", "",
            f"Machine: {m['cpu']}, {m['cores']} cores, {m['system']}; load before {load()}.", ""]
    for line in head:
        log(line)
    md += head
    report = {"machine": m, "quick": a.quick, "load_before": load(), "sections": {}}
    run = Runner(str(Path(a.bin).resolve()), out, log, pythonpath)
    t_all, cpu_all = time.monotonic(), children_cpu()
    for name in only:
        title, fn = SECTIONS[name]
        d = out / name
        d.mkdir(exist_ok=True)
        log(f"## {title}")
        t0, c0 = time.monotonic(), children_cpu()
        kw = ({"jobs": a.jobs} if name in ("loop", "paper_field", "decisions", "margins", "fire_error", "capture_radii",
                                           "speed_noise", "net_design")
              else {"tests": a.tests} if name == "calibration" else {})
        lines, fig = fn(run, d, a.quick, **kw)
        wall, cpu = time.monotonic() - t0, children_cpu() - c0
        lines = [f"## {title}", ""] + lines + ["", f"({name}: {wall:.1f} s wall, {cpu:.1f} s CPU, load {load()})", ""]
        for line in lines[1:]:
            log(line)
        md += lines
        report["sections"][name] = {"figures": fig, "wall_seconds": wall, "cpu_seconds": cpu, "load_after": load()}
    wall, cpu = time.monotonic() - t_all, children_cpu() - cpu_all
    tail = f"Total: {wall:.1f} s wall, {cpu:.1f} s CPU; load after {load()}."
    log(tail)
    md.append(tail)
    report.update({"wall_seconds": wall, "cpu_seconds": cpu, "load_after": load(),
                   "failed_commands": [{"argv": f[0], "exit": f[1], "stderr": f[2]} for f in run.failed]})
    (out / "report.md").write_text("\n".join(md) + "\n")
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    if run.failed:
        log(f"report: {len(run.failed)} command(s) failed (report.json failed_commands)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
