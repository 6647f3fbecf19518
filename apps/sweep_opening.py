#!/usr/bin/env python3
"""Sweeps of how the net opens against its launch parameters (issue 9, D4), and the check of the
tethered-net literature's trend (Zhang, Tao, Chen, Feng and Zhang, "A simplified model for fast
analysis of the deployment dynamics of tethered-net in space", Adv. Space Res. 68 (2021)
1960-1974: the distance flown to the largest net area is mainly set by the net's circumcircle
radius and the ejection angle).

    python3 apps/sweep_opening.py OUT_DIR [--config SCENARIO] [--set key=value ...] [--quick]

Every shot is the full mass-spring model (netcatch.net_shot) from SCENARIO (default
scenarios/net_drag_free.yaml: the drag-free 50 g net at spread 25 deg, the default net until
2026-12-25, which the figures of README "Thread material" were swept from; the default net of today,
air drag with 250 g weights and nylon damping, is --config scenarios/net_default.yaml) with one
parameter changed, each sweep run twice: drag-free
(net.drag_model=none) and with air drag (net.drag_model=air, drag_coefficient 1.2 unless --set
says otherwise). Swept: launch.spread_angle_deg, the corner mass ratio (net.corner_mass over the
knot grid's mass), the launch speed (launch.speed and launch.corner_speed scaled together),
net.corner_thread_length, and the circumcircle radius (net.side_length; R = side / sqrt 2 +
corner_thread_length, the radius the corner masses reach when the net is flat and taut).

Writes OUT_DIR/sweep.csv (one row per shot: the swept key and value, drag, and the opening
summary of net/opening.h), OUT_DIR/trend.json (the literature check: signs and the slope against
the kinematic estimate S* = (1 - fold_scale) R cot(theta)) and OUT_DIR/sweep.png. Exit 2 on bad
input (the ConfigError of the key), nothing written.

The kinematic estimate is the simplest reading of Zhang et al.'s result: the corner masses fly on
straight lines at the ejection angle theta until they reach the circumcircle radius, so the net is
at its largest after an axial flight of (R - R0) cot(theta), R0 = fold_scale R where they start;
momentum shared with the net slows the corners along and across the axis alike, which changes the
time to full opening but not the distance (hence "mainly" R and theta).
"""
import argparse
import csv
import json
import math
import pathlib
import sys

import numpy as np

SUMMARY_KEYS = ["max_mouth_fraction", "t_at_max_s", "axial_distance_at_max_m", "window_4_8m_min_fraction",
                "open_60pct_from_m", "open_60pct_to_m", "max_pocket_area_m2", "max_corner_diagonal_m"]
AT_KEYS = ["4m", "5m", "6m", "8m"]


def sweeps(quick):
    full = {
        "launch.spread_angle_deg": [10, 15, 20, 25, 30, 35, 40],
        "corner_mass_ratio": [0.5, 1.0, 2.0, 3.0, 5.0, 8.0],
        "launch_speed_scale": [0.5, 0.75, 1.0, 1.25, 1.5],
        "net.corner_thread_length": [0.1, 0.2, 0.3, 0.45, 0.6],
        "net.side_length": [1.0, 1.5, 2.0, 2.5, 3.0],
    }
    if quick:
        return {k: [v[0], v[len(v) // 2], v[-1]] for k, v in full.items()}
    return full


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path)
    ap.add_argument("--config", default=None, help="scenario YAML (default: scenarios/net_drag_free.yaml)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override for every shot")
    ap.add_argument("--quick", action="store_true", help="3 values per sweep (a smoke run)")
    ap.add_argument("--duration", type=float, default=1.0, help="s of flight per shot (default 1.0)")
    args = ap.parse_args()

    import netcatch  # noqa: E402  (after argparse: --help works without the extension)

    if args.config is None:
        args.config = "net_drag_free"  # a shipped scenario by name (netcatch.resolve_config)

    base = list(args.set) + [f"duration={args.duration}", "output.rate_hz=500"]
    try:
        cfg0 = netcatch.resolve_config(args.config, base)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    net0, launch0 = cfg0["net"], cfg0["launch"]
    # Knot-grid mass (eq. (1) without the corner masses): threads 2 Ns (Ns - 1) l0 + Ns^2 knots.
    ns, side = net0["nodes_per_side"], net0["side_length"]
    area = math.pi * net0["thread_radius"] ** 2
    grid_mass = net0["thread_density"] * area * 2 * ns * (ns - 1) * side / (ns - 1) + \
        net0["knot_density"] * area * net0["knot_length"] * ns * ns

    def overrides_for(key, value):
        if key == "corner_mass_ratio":
            return [f"net.corner_mass={value * grid_mass / 4}"]
        if key == "launch_speed_scale":
            return [f"launch.speed={launch0['speed'] * value}", f"launch.corner_speed={launch0['corner_speed'] * value}"]
        return [f"{key}={value}"]

    drags = {"none": ["net.drag_model=none"],
             "air": ["net.drag_model=air"] + ([] if any(s.startswith("net.drag_coefficient=") for s in args.set)
                                               else ["net.drag_coefficient=1.2"])}
    rows = []
    for key, values in sweeps(args.quick).items():
        for value in values:
            for drag, dset in drags.items():
                sets = base + dset + overrides_for(key, value)
                try:
                    r = netcatch.net_shot(args.config, sets)
                except ValueError as e:
                    print(f"error: {e}", file=sys.stderr)
                    return 2
                if r["status"].get("status") != "complete":
                    print(f"warning: {key}={value} drag={drag}: {r['status']}", file=sys.stderr)
                o = r["opening"]
                cfg = netcatch.resolve_config(args.config, sets)
                R = cfg["net"]["side_length"] / math.sqrt(2) + cfg["net"]["corner_thread_length"]
                theta = math.radians(cfg["launch"]["spread_angle_deg"])
                row = {"key": key, "value": value, "drag": drag, "circumradius_m": R,
                       "kinematic_distance_m": (1 - cfg["launch"]["fold_scale"]) * R / math.tan(theta)}
                row.update({k: o[k] for k in SUMMARY_KEYS})
                row.update({f"fraction_at_{k}": o["mouth_fraction_at_axial_distance"].get(k) for k in AT_KEYS})
                rows.append(row)
                print(f"{key}={value:<6} drag={drag:<4} max {o['max_mouth_fraction']:.3f} at "
                      f"{o['axial_distance_at_max_m']:.2f} m (kinematic {row['kinematic_distance_m']:.2f} m), "
                      f"4-8 m min {o['window_4_8m_min_fraction']}", flush=True)

    trend = {}
    for drag in drags:
        t = {}
        for key, sign in (("net.side_length", +1), ("net.corner_thread_length", +1), ("launch.spread_angle_deg", -1)):
            sel = [r for r in rows if r["key"] == key and r["drag"] == drag]
            xs = np.array([r["value"] for r in sel], float)
            ys = np.array([r["axial_distance_at_max_m"] for r in sel], float)
            ks = np.array([r["kinematic_distance_m"] for r in sel], float)
            slope = float(np.polyfit(xs, ys, 1)[0])
            ratio = float(np.polyfit(ks, ys, 1)[0]) if np.ptp(ks) > 0 else float("nan")
            t[key] = {"values": xs.tolist(), "distance_at_max_m": ys.tolist(), "kinematic_m": ks.tolist(),
                      "slope_m_per_unit": slope, "literature_sign": sign, "sign_agrees": bool(np.sign(slope) == sign),
                      "measured_over_kinematic": (ys / ks).tolist(), "slope_against_kinematic": ratio}
        # Mass ratio and speed: "mainly" R and theta -- the distance should move little.
        for key in ("corner_mass_ratio", "launch_speed_scale"):
            sel = [r for r in rows if r["key"] == key and r["drag"] == drag]
            ys = np.array([r["axial_distance_at_max_m"] for r in sel], float)
            t[key] = {"values": [r["value"] for r in sel], "distance_at_max_m": ys.tolist(),
                      "relative_spread": float(np.ptp(ys) / np.mean(ys))}
        trend[drag] = t

    args.out_dir.mkdir(parents=True, exist_ok=True)
    with open(args.out_dir / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    (args.out_dir / "trend.json").write_text(json.dumps(trend, indent=2) + "\n")
    plot(rows, args.out_dir / "sweep.png")
    print(f"wrote {args.out_dir}/sweep.csv, trend.json, sweep.png")
    return 0


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(dict.fromkeys(r["key"] for r in rows))
    fig, axes = plt.subplots(3, len(keys), figsize=(3.6 * len(keys), 9), squeeze=False)
    labels = {"axial_distance_at_max_m": "axial distance at max (m)", "max_mouth_fraction": "max mouth fraction",
              "window_4_8m_min_fraction": "min fraction over 4-8 m"}
    for j, key in enumerate(keys):
        for i, metric in enumerate(labels):
            ax = axes[i][j]
            for drag, style in (("none", "o-"), ("air", "s--")):
                sel = [r for r in rows if r["key"] == key and r["drag"] == drag]
                ys = [np.nan if r[metric] is None else r[metric] for r in sel]
                ax.plot([r["value"] for r in sel], ys, style, label=f"drag {drag}")
                if metric == "axial_distance_at_max_m":
                    ax.plot([r["value"] for r in sel], [r["kinematic_distance_m"] for r in sel], ":", color="gray",
                            label="(1-f) R cot(theta)" if drag == "none" else None)
            if metric != "axial_distance_at_max_m":
                ax.axhline(0.6, color="k", lw=0.5, ls="--")
            ax.set_xlabel(key)
            ax.set_ylabel(labels[metric])
            ax.grid(alpha=0.3)
            if i == 0 and j == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


if __name__ == "__main__":
    sys.exit(main())
