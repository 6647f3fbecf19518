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

The machine (CPU, cores, load before and after) and the wall and CPU time of every section are
printed and recorded: timings are only comparable at a like load. Exit 0 when every command ran
(exit 0, or 3 for a batch with failed trials, which the table then shows), 1 otherwise, 2 for bad
arguments. Not regenerated here: the tables of the studies added later (issues 9-11: net design,
capture radii, fire error, contact speed; their commands are beside them in the README).
"""

import argparse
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
    def __init__(self, binary, out, log):
        self.bin, self.out, self.log, self.failed = binary, out, log, []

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

    def cell(k, sk):
        x, lo_hi = sk.get(k), sk.get(f"{k}_ci") or [None, None]
        if x is None:
            return "-"
        return f"{x:.2f}" + ("" if None in lo_hi else f" {ci(*lo_hi)}")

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


SECTIONS = {
    "envelope": ("The flying envelope: lookup tables and validation", section_envelope),
    "loop": ("Where the loop decides: the loop's capture table", section_loop),
    "paper_field": ("The cooperative pursuit loop: paper_field capture rates", section_paper_field),
    "integrators": ("Integrators and performance", section_integrators),
    "decisions": ("Where the loop decides: the decision-state table", section_decisions),
    "calibration": ("Calibrating the launch to a measured shot", section_calibration),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output folder (report.md, report.json, each command's outputs)")
    ap.add_argument("--bin", default=str(REPO / "build" / "apps" / "netcatch"), help="the netcatch program")
    ap.add_argument("--quick", action="store_true", help="smoke sizes (CI): the tables' layout, not their figures")
    ap.add_argument("--only", default="", help="comma-separated sections: " + ", ".join(SECTIONS))
    ap.add_argument("--jobs", type=int, default=2, help="threads of the batches (default 2)")
    ap.add_argument("--tests", default=str(REPO / "build" / "test" / "unit"),
                    help="folder of the build's test programs (the calibration section's calibrate_validation_test)")
    a = ap.parse_args()
    only = [s for s in a.only.split(",") if s] or list(SECTIONS)
    unknown = [s for s in only if s not in SECTIONS]
    if unknown:
        ap.error(f"--only: unknown section(s) {', '.join(unknown)}; expected some of {', '.join(SECTIONS)}")
    if a.jobs < 1:
        ap.error(f"--jobs: {a.jobs} must be >= 1")
    if not (Path(a.bin).is_file() and os.access(a.bin, os.X_OK)):
        ap.error(f"--bin: '{a.bin}' is not an executable file (build it: cmake --build build --target netcatch)")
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
    run = Runner(a.bin, out, log)
    t_all, cpu_all = time.monotonic(), children_cpu()
    for name in only:
        title, fn = SECTIONS[name]
        d = out / name
        d.mkdir(exist_ok=True)
        log(f"## {title}")
        t0, c0 = time.monotonic(), children_cpu()
        kw = ({"jobs": a.jobs} if name in ("loop", "paper_field", "decisions")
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
