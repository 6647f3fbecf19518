#!/usr/bin/env python3
"""The estimate's error at the moments the loop fires (issue 10): how far the target state a pursuer
decides on (its own estimate) is from the truth, in the shooter frame S, and what rim margin that asks for.

    python3 apps/study_fire_error.py --out OUT --runs LABEL=SCENARIO:FIRST-LAST[:key=value,...] [...]
        [--jobs 2] [--cli PATH]       runs `netcatch run SCENARIO --seed S --set output.decision_states=true`
                                      for every seed into OUT/LABEL/S, then analyses them
    python3 apps/study_fire_error.py --out OUT --from LABEL=DIR_GLOB [...]   analyses existing run folders

Per fire event (events.csv, kind fire): the shooter frame S from the decision log's muzzle and launch
axis at that control step (net/envelope.cc ShooterFrame: x_S the axis, y_S = normalise(z x axis),
z_S = x_S x y_S), the true target in S from the same row (decisions.csv x_S.. and vx_S..: absolute
velocity in S), and the estimate the decision used: estimator 0's latest row at or before t
(estimates.csv; the network updates at estimation.rate and the control holds it). e = estimate - truth.
Check: the estimate's position in S must equal summary.json's estimate_in_shooter_frame (C++), and the
truth's its truth_in_shooter_frame; the largest difference is printed and stored (max_check_m).

What the rim test (net/envelope_table.h CaptureRim) needs: it fires when rho + m <= r(theta), rho the
target's offset from the net's centre where the net's plane passes it, predicted as p + v t_c. The
error of that offset across the axis is e_lat = e_p(y, z) + e_v(y, z) t_c; t_c (plane crossing) is
fitted on the shots that touched, t_c = a + b x_S from their first contact. By the triangle inequality
rho_true <= rho_est + |e_lat|, so a margin m = m_state + q90(|e_lat|) keeps rho_true + m_state <= r on
>= 90 % of the fires whatever their clearance (candidate `bound`); only e_lat's radial component moves
rho, and its one-sided 90th percentile over directions uniform on the circle gives candidate `radial`.
The covariance check: |e_p|^2 / tr(M_pp) at the estimate's own time (mean 1 when M is a calibrated
covariance; the STT's M is covariance-like, estimators.h) and the rank correlation of |e_p| with
sqrt(tr M_pp) (estimates.csv cov_trace_p).

Writes OUT/fires.csv (a row per fire), OUT/summary.json (quantiles per group and pooled, t_c fit,
calibration, candidate margins) and prints the tables.
"""
import argparse
import csv
import glob
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
STATE_MARGIN = 0.05  # m, the state-level rim margin of issue 10's loop-state validation (README)


def read_csv(path):
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        rows = [[float(x) for x in row] for row in r]
    return {c: i for i, c in enumerate(head)}, (np.array(rows) if rows else np.zeros((0, len(head))))


def shooter_frame(axis):
    """R_WS: columns x_S (the launch axis), y_S, z_S (net/envelope.cc ShooterFrame)."""
    a = axis / np.linalg.norm(axis)
    up = np.array([1.0, 0, 0]) if abs(a[2]) > 0.99 else np.array([0, 0, 1.0])
    u = np.cross(up, a)
    u /= np.linalg.norm(u)
    return np.column_stack([a, u, np.cross(a, u)])


def fires_of_run(d):
    """One dict per fire of the run folder d."""
    d = Path(d)
    ci, D = read_csv(d / "decisions.csv")
    ei, E = read_csv(d / "estimates.csv")
    ti, T = read_csv(d / "target.csv")
    E = E[(E[:, ei["estimator"]] == 0) & (E[:, ei["initialised"]] == 1)]
    shots = {(round(s["t_fire"], 6), s["shooter"]): s for s in json.loads((d / "summary.json").read_text())["shots"]}
    out = []
    with open(d / "events.csv") as f:
        events = [(float(r["t"]), int(r["pursuer"])) for r in csv.DictReader(f) if r["kind"] == "fire"]
    for t, i in events:
        m = (np.abs(D[:, ci["t"]] - t) < 1e-6) & (D[:, ci["pursuer"]] == i)
        em = (E[:, ei["pursuer"]] == i) & (E[:, ei["t"]] <= t + 1e-9)
        if not m.any() or not em.any():
            raise SystemExit(f"{d}: fire at t = {t} by pursuer {i} has no decision row or estimate")
        r, e = D[m][0], E[em][-1]
        R = shooter_frame(r[[ci["axis_x"], ci["axis_y"], ci["axis_z"]]])
        mu = r[[ci["muzzle_x"], ci["muzzle_y"], ci["muzzle_z"]]]
        p_S, v_S = r[[ci["x_S"], ci["y_S"], ci["z_S"]]], r[[ci["vx_S"], ci["vy_S"], ci["vz_S"]]]
        p_est, v_est = e[[ei["px"], ei["py"], ei["pz"]]], e[[ei["vx"], ei["vy"], ei["vz"]]]
        t_est = e[ei["t"]]
        pe_S, ve_S = R.T @ (p_est - mu), R.T @ v_est
        k = int(np.argmin(np.abs(T[:, ti["t"]] - t_est)))
        own = np.linalg.norm(p_est - T[k, [ti["px"], ti["py"], ti["pz"]]])  # at the estimate's own time
        sh = shots.get((round(t, 6), i))
        if sh is None:
            raise SystemExit(f"{d}: fire at t = {t} by pursuer {i} is not in summary.json's shots")
        check = max(np.max(np.abs(np.array(sh["estimate_in_shooter_frame"]) - pe_S)),
                    np.max(np.abs(np.array(sh["truth_in_shooter_frame"]) - p_S)))
        out.append(dict(run=str(d), t=t, pursuer=i, verdict=sh["verdict"],
                        t_contact=(sh["t_contact"] - t) if sh["t_contact"] is not None else float("nan"),
                        age=t - t_est, p_S=p_S, v_S=v_S, pe_S=pe_S, ve_S=ve_S, e_p=pe_S - p_S, e_v=ve_S - v_S,
                        e_own=own, cov_trace_p=e[ei["cov_trace_p"]], a_W=r[[ci["target_ax"], ci["target_ay"], ci["target_az"]]],
                        ev_W=v_est - r[[ci["target_vx"], ci["target_vy"], ci["target_vz"]]], check=check))
    return out


def spearman(a, b):
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


def quant(x):
    return {"median": float(np.median(x)), "q90": float(np.percentile(x, 90)), "q99": float(np.percentile(x, 99)),
            "max": float(np.max(x))}


def group_stats(f, tc_coef):
    e_p = np.array([x["e_p"] for x in f])
    e_v = np.array([x["e_v"] for x in f])
    x_S = np.array([x["p_S"][0] for x in f])
    tc = tc_coef[0] + tc_coef[1] * x_S
    lat = e_p[:, 1:] + e_v[:, 1:] * tc[:, None]
    th = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    radial = (lat @ np.column_stack([np.cos(th), np.sin(th)]).T).ravel()
    e_own = np.array([x["e_own"] for x in f])
    tr = np.array([x["cov_trace_p"] for x in f])
    a_W, ev_W = np.array([x["a_W"] for x in f]), np.array([x["ev_W"] for x in f])
    tau = float(-np.sum(ev_W * a_W) / np.sum(a_W * a_W)) if np.sum(a_W * a_W) > 0 else float("nan")
    return {
        "fires": len(f),
        "captured": sum(x["verdict"] == "captured" for x in f),
        "along_abs_m": quant(np.abs(e_p[:, 0])),
        "across_m": quant(np.hypot(e_p[:, 1], e_p[:, 2])),
        "velocity_across_mps": quant(np.hypot(e_v[:, 1], e_v[:, 2])),
        "lateral_at_crossing_m": quant(np.hypot(lat[:, 0], lat[:, 1])),
        "lateral_radial_q90_m": float(np.percentile(radial, 90)),
        "age_s": quant(np.array([x["age"] for x in f])),
        "velocity_lag_s": tau,  # least squares e_v = -tau a (world)
        "velocity_lag_residual_median_mps": float(np.median(np.linalg.norm(ev_W + tau * a_W, axis=1))),
        "nees_trace": {"mean": float(np.mean(e_own ** 2 / tr)), "median": float(np.median(e_own ** 2 / tr)),
                       "spearman_err_sigma": spearman(e_own, np.sqrt(tr)),
                       "sqrt_trace_median_m": float(np.median(np.sqrt(tr)))},
    }


def run_group(cli, out, label, spec, jobs):
    scen, rest = spec.split(":", 1)
    seeds, _, sets = rest.partition(":")
    a, b = (int(s) for s in seeds.split("-"))
    args = [x for kv in sets.split(",") if kv for x in ("--set", kv)]

    def one(seed):
        d = out / label / str(seed)
        r = subprocess.run([cli, "run", scen, "--seed", str(seed), "--quiet", "--no-plots", "--set",
                            "output.decision_states=true", *args, "--out", str(d)], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"netcatch run {scen} --seed {seed}: exit {r.returncode}: {r.stderr[-2000:]}")
        return d

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        return list(ex.map(one, range(a, b + 1)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--runs", nargs="*", default=[], help="LABEL=SCENARIO:FIRST-LAST[:key=value,...]")
    ap.add_argument("--from", dest="existing", nargs="*", default=[], help="LABEL=DIR_GLOB")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cli", default=os.environ.get("NETCATCH_CLI", str(REPO / "build" / "apps" / "netcatch")))
    a = ap.parse_args()
    if not a.runs and not a.existing:
        ap.error("give --runs or --from")
    a.out.mkdir(parents=True, exist_ok=True)
    groups = {}
    for g in a.runs:
        label, spec = g.split("=", 1)
        groups[label] = run_group(a.cli, a.out, label, spec, a.jobs)
    for g in a.existing:
        label, pat = g.split("=", 1)
        groups[label] = sorted(Path(p) for p in glob.glob(pat))
    fires = {label: [x for d in dirs for x in fires_of_run(d)] for label, dirs in groups.items()}
    pooled = [x for f in fires.values() for x in f]
    if not pooled:
        raise SystemExit("no fire in any run")
    touched = [x for x in pooled if np.isfinite(x["t_contact"])]
    if len(touched) >= 2:
        A = np.column_stack([np.ones(len(touched)), [x["p_S"][0] for x in touched]])
        tc_coef = np.linalg.lstsq(A, np.array([x["t_contact"] for x in touched]), rcond=None)[0].tolist()
    else:  # too few contacts to fit: the net at ~20 m/s
        tc_coef = [0.0, 1 / 20.0]
    res = {"tc_fit": {"a_s": tc_coef[0], "b_s_per_m": tc_coef[1], "shots": len(touched)},
           "max_check_m": float(max(x["check"] for x in pooled)),
           "groups": {label: group_stats(f, tc_coef) for label, f in fires.items() if f},
           "pooled": group_stats(pooled, tc_coef)}
    p = res["pooled"]
    res["candidates_m"] = {"state_margin": STATE_MARGIN,
                           "bound": STATE_MARGIN + p["lateral_at_crossing_m"]["q90"],
                           "radial": STATE_MARGIN + p["lateral_radial_q90_m"]}
    with open(a.out / "fires.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["group", "run", "t", "pursuer", "verdict", "t_contact", "age", "x_S", "y_S", "z_S",
                    "est_x_S", "est_y_S", "est_z_S", "e_x", "e_y", "e_z", "e_vx", "e_vy", "e_vz", "cov_trace_p"])
        for label, f in fires.items():
            for x in f:
                w.writerow([label, x["run"], x["t"], x["pursuer"], x["verdict"], x["t_contact"], x["age"], *x["p_S"],
                            *x["pe_S"], *x["e_p"], *x["e_v"], x["cov_trace_p"]])
    (a.out / "summary.json").write_text(json.dumps(res, indent=1))
    print(f"check against summary.json (estimate and truth in S): max {res['max_check_m']:.2e} m")
    print(f"t_c = {tc_coef[0]:.4f} + {tc_coef[1]:.4f} x_S (s, m), from {len(touched)} shots that touched")
    print("| fires | n | captured | along abs median / q90 | across median / q90 / q99 | vel. across median / q90 "
          "| at crossing median / q90 / q99 | radial q90 | lag tau | NEES(trace) mean | Spearman |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, s in list(res["groups"].items()) + [("pooled", p)]:
        q = lambda k: s[k]
        print(f"| {label} | {s['fires']} | {s['captured']} | {q('along_abs_m')['median']:.3f} / {q('along_abs_m')['q90']:.3f} "
              f"| {q('across_m')['median']:.3f} / {q('across_m')['q90']:.3f} / {q('across_m')['q99']:.3f} "
              f"| {q('velocity_across_mps')['median']:.2f} / {q('velocity_across_mps')['q90']:.2f} "
              f"| {q('lateral_at_crossing_m')['median']:.3f} / {q('lateral_at_crossing_m')['q90']:.3f} / "
              f"{q('lateral_at_crossing_m')['q99']:.3f} | {s['lateral_radial_q90_m']:.3f} | {s['velocity_lag_s']:.2f} s "
              f"| {s['nees_trace']['mean']:.1f} | {s['nees_trace']['spearman_err_sigma']:.2f} |")
    c = res["candidates_m"]
    print(f"candidate rim margins (m): bound {c['bound']:.3f}, radial {c['radial']:.3f} (state margin {STATE_MARGIN})")


if __name__ == "__main__":
    sys.exit(main())
