#!/usr/bin/env python3
"""Draw a net shot written by `netcatch net`: the net at a few instants, side view (x-z) and
front view (y-z), with the corner-mass trajectories.

    python3 apps/plot_net.py OUT_DIR [--png FILE] [--times 0,0.05,0.1,0.2,0.4]

Reads OUT_DIR/nodes.npz (t, positions, threads) and writes OUT_DIR/net.png by default.
"""
import argparse
import pathlib
import sys

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path)
    ap.add_argument("--png", type=pathlib.Path, default=None)
    ap.add_argument("--times", default="0,0.05,0.1,0.2,0.4", help="instants to draw, s (comma-separated)")
    a = ap.parse_args()
    npz = a.out_dir / "nodes.npz"
    if not npz.is_file():
        print(f"plot_net: {npz} not found (run netcatch net with output.nodes: true)", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_net: matplotlib is not installed (pip install matplotlib)", file=sys.stderr)
        return 2
    d = np.load(npz)
    t, pos, threads = d["t"], d["positions"], d["threads"]
    n = pos.shape[1]
    corners = np.arange(n - 4, n)
    wanted = [float(x) for x in a.times.split(",") if x.strip()]
    frames = sorted({int(np.argmin(np.abs(t - w))) for w in wanted if w <= t[-1] + 1e-12})
    fig, (side, front) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [2.2, 1]})
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(frames)))
    for colour, k in zip(colours, frames):
        p = pos[k]
        for ax, (i, j) in ((side, (0, 2)), (front, (1, 2))):
            segs = np.stack([p[threads[:, 0]][:, [i, j]], p[threads[:, 1]][:, [i, j]]], axis=1)
            from matplotlib.collections import LineCollection
            ax.add_collection(LineCollection(segs, colors=[colour], linewidths=0.4))
            ax.plot(p[corners, i], p[corners, j], "o", color=colour, ms=3)
        side.annotate(f"{t[k]:.2f} s", (p[:, 0].mean(), p[:, 2].max() + 0.1), ha="center", fontsize=8, color=colour)
    for c in corners:
        side.plot(pos[:, c, 0], pos[:, c, 2], "-", color="0.6", lw=0.6, zorder=0)
        front.plot(pos[:, c, 1], pos[:, c, 2], "-", color="0.6", lw=0.6, zorder=0)
    side.set(xlabel="x (m, launch axis)", ylabel="z (m, up)", title="side view")
    front.set(xlabel="y (m)", ylabel="z (m)", title="front view")
    for ax in (side, front):
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.grid(alpha=0.3)
    fig.suptitle(f"netcatch net: {n} nodes, {len(threads)} threads; grey: corner-mass paths")
    fig.tight_layout()
    png = a.png or (a.out_dir / "net.png")
    fig.savefig(png, dpi=110)
    print(f"plot_net: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
