#!/usr/bin/env python3
"""Draw how a net shot opens (issue 9): the mouth area against the distance flown along the gun
axis (and time), the pocket area and the corner-mass separation, and snapshots of the net seen
along its flight (projected on the plane normal to the centre of mass's velocity, as the mouth
area is measured; net/opening.h).

    python3 apps/plot_opening.py OUT_DIR [OUT_DIR2 ...] [--png FILE] [--labels a,b] [--times 0.1,0.2,0.3,0.4]

Reads OUT_DIR/opening.csv (written by `netcatch net` and `netcatch shoot`) and, for the
snapshots, OUT_DIR/nodes.npz of the first folder. Several folders are drawn on the same axes
(e.g. two launch models). Writes OUT_DIR/opening.png by default. The band 4-8 m is the range the
pursuers fire at; the dashed line is the 60 % goal of issue 9.
"""
import argparse
import csv
import pathlib
import sys

import numpy as np
from plot_common import pyplot


def read_opening(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def plane_basis(n):
    """Two unit vectors spanning the plane normal to n: e1 horizontal (normal to z), e2 = n x e1."""
    up = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.99 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(up, n)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dirs", type=pathlib.Path, nargs="+")
    ap.add_argument("--png", type=pathlib.Path, default=None)
    ap.add_argument("--labels", default=None, help="legend label per folder (comma-separated)")
    ap.add_argument("--times", default="0.1,0.2,0.3,0.4", help="snapshot instants, s (comma-separated)")
    a = ap.parse_args()
    for d in a.out_dirs:
        if not (d / "opening.csv").is_file():
            print(f"plot_opening: {d / 'opening.csv'} not found (run netcatch net or netcatch shoot)", file=sys.stderr)
            return 2
    labels = a.labels.split(",") if a.labels else [d.name for d in a.out_dirs]
    if len(labels) != len(a.out_dirs):
        print(f"plot_opening: --labels names {len(labels)} runs, {len(a.out_dirs)} folders given", file=sys.stderr)
        return 2
    try:
        times = [float(x) for x in a.times.split(",") if x.strip()]
    except ValueError:
        print(f"plot_opening: --times {a.times!r} must be comma-separated numbers (s)", file=sys.stderr)
        return 2
    plt = pyplot("plot_opening")
    if plt is None:
        return 2
    from matplotlib.collections import LineCollection

    runs = [read_opening(d / "opening.csv") for d in a.out_dirs]
    npz = a.out_dirs[0] / "nodes.npz"
    snaps = npz.is_file()
    fig = plt.figure(figsize=(13, 8.5 if snaps else 4.8))
    grid = fig.add_gridspec(2 if snaps else 1, 3, height_ratios=[1, 0.9] if snaps else [1])
    ax_x, ax_t, ax_c = (fig.add_subplot(grid[0, i]) for i in range(3))
    for o, label in zip(runs, labels):
        line, = ax_x.plot(o["axial_distance_m"], o["mouth_fraction"], label=label)
        open_ = o["mouth_fraction"] > 0
        nominal = np.median(o["mouth_area_m2"][open_] / o["mouth_fraction"][open_]) if open_.any() else np.nan
        ax_x.plot(o["axial_distance_m"], o["pocket_area_m2"] / nominal, ":", color=line.get_color())
        ax_t.plot(o["t_s"], o["mouth_fraction"], color=line.get_color(), label=label)
        ax_c.plot(o["axial_distance_m"], o["corner_diagonal_m"], color=line.get_color(), label=label)
    ax_x.axvspan(4, 8, color="0.9", zorder=0)
    ax_x.axhline(0.6, ls="--", color="0.4", lw=0.8)
    ax_x.set(xlabel="distance along the gun axis (m)", ylabel="area / nominal",
             title="mouth (solid) and pocket (dotted)")
    ax_t.axhline(0.6, ls="--", color="0.4", lw=0.8)
    ax_t.set(xlabel="t (s)", ylabel="mouth area / nominal", title="mouth area over time")
    ax_c.set(xlabel="distance along the gun axis (m)", ylabel="m", title="corner-mass diagonal")
    for ax in (ax_x, ax_t, ax_c):
        ax.grid(alpha=0.3)
        ax.set_ylim(bottom=0)
    ax_x.legend(fontsize=8)

    if snaps:
        d = np.load(npz)
        t, pos, threads = d["t"], d["positions"], d["threads"]
        o = runs[0]
        frames = sorted({int(np.argmin(np.abs(t - w))) for w in times if w <= t[-1] + 1e-12})
        sub = grid[1, :].subgridspec(1, max(len(frames), 1))
        for i, k in enumerate(frames):
            ax = fig.add_subplot(sub[0, i])
            j = int(np.argmin(np.abs(o["t_s"] - t[k])))
            n = np.array([o["dir_x"][j], o["dir_y"][j], o["dir_z"][j]])
            e1, e2 = plane_basis(n)
            p = pos[k] - pos[k].mean(axis=0)
            xy = np.stack([p @ e1, p @ e2], axis=1)
            ax.add_collection(LineCollection(np.stack([xy[threads[:, 0]], xy[threads[:, 1]]], axis=1),
                                             colors="tab:blue", linewidths=0.4))
            ax.plot(xy[-4:, 0], xy[-4:, 1], "o", color="tab:red", ms=3)
            ax.set_aspect("equal")
            ax.autoscale_view()
            ax.set_title(f"t = {t[k]:.2f} s, {o['axial_distance_m'][j]:.1f} m: {100 * o['mouth_fraction'][j]:.0f} %",
                         fontsize=9)
            ax.tick_params(labelsize=7)
    fig.suptitle("netcatch: net opening (area on the plane normal to the net's mean velocity)")
    fig.tight_layout()
    png = a.png or (a.out_dirs[0] / "opening.png")
    fig.savefig(png, dpi=100)
    print(f"plot_opening: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
