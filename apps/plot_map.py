#!/usr/bin/env python3
"""Draw the capture map written by `netcatch shoot map`: one picture per range, the grid of target
positions in the plane normal to the gun axis through the net centre's aim point (offset along y_S,
left; height along z_S, up), each point coloured by its verdict (or by its capture probability
when the map has perturbed twins), the aim point, the captured region outlined and the captured
radius drawn.

    python3 apps/plot_map.py OUT_DIR

Reads OUT_DIR/map.csv and OUT_DIR/ranges.csv; writes OUT_DIR/map_<range>m.png for each range
(`netcatch shoot map` draws them itself unless --no-plots).
"""
import argparse
import csv
import pathlib
import sys

import numpy as np

COLOURS = {"captured": "#2a9d4b", "grazed": "#f4a261", "missed": "#bbbbbb"}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path)
    a = ap.parse_args()
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle
    except ImportError:
        print("plot_map: matplotlib is not installed (pip install matplotlib)", file=sys.stderr)
        return 2
    cells = read(a.out_dir / "map.csv")
    ranges = read(a.out_dir / "ranges.csv")
    for rg in ranges:
        R = float(rg["range_m"])
        pts = [c for c in cells if float(c["range_m"]) == R]
        y = np.array([float(c["offset_m"]) for c in pts])
        z = np.array([float(c["height_m"]) for c in pts])
        prob = np.array([float(c["capture_probability"]) for c in pts])
        twins = int(pts[0]["twins"]) if pts else 0
        ys, zs = np.unique(y), np.unique(z)
        dy = np.min(np.diff(ys)) if len(ys) > 1 else (np.min(np.diff(zs)) if len(zs) > 1 else 0.1)
        dz = np.min(np.diff(zs)) if len(zs) > 1 else dy
        fig, ax = plt.subplots(figsize=(8.4, 5.6))
        for c, yy, zz, p in zip(pts, y, z, prob):
            colour = COLOURS.get(c["outcome"], "k") if twins == 0 else plt.cm.RdYlGn(p)
            ax.add_patch(plt.Rectangle((yy - dy / 2, zz - dz / 2), dy, dz, color=colour, ec="white", lw=0.5))
            if c["flips"] == "yes":
                ax.plot(yy, zz, "x", color="k", ms=5)
        # The captured region: the outline of the points that count as captured (probability >= 0.5).
        if len(ys) > 1 and len(zs) > 1:
            grid = np.full((len(zs), len(ys)), np.nan)
            for yy, zz, p in zip(y, z, prob):
                grid[np.searchsorted(zs, zz), np.searchsorted(ys, yy)] = p
            ax.contour(ys, zs, grid, levels=[0.5], colors="k", linewidths=1.5)
        radius = float(rg["captured_radius_m"])
        if radius > 0:
            ax.add_patch(Circle((0, 0), radius, fill=False, ls="--", ec="navy", lw=1))
        ax.plot(0, 0, "*", color="navy", ms=14, mec="white")
        ax.set_xlim(y.min() - dy, y.max() + dy)
        ax.set_ylim(z.min() - dz, z.max() + dz)
        ax.set_aspect("equal")
        ax.set(xlabel="offset along y_S (m, left of the axis)", ylabel="height along z_S (m, up)")
        lower = " (lower bound)" if rg["radius_is_lower_bound"] == "yes" else ""
        ax.set_title(f"range {R:g} m: net centre arrives at {float(rg['t_arrival_s']):.3f} s, drop "
                     f"{float(rg['aim_drop_m']):.3f} m\ncaptured {rg['captured']}, grazed {rg['grazed']}, missed "
                     f"{rg['missed']} of {rg['points']}; captured radius {radius:.3f} m{lower}", fontsize=9)
        handles = [Line2D([], [], marker="*", color="navy", ls="", ms=10, label="aim point (net centre)"),
                   Line2D([], [], color="navy", ls="--", label="captured radius"),
                   Line2D([], [], color="k", label="captured region")]
        if twins == 0:
            handles += [Line2D([], [], marker="s", color=COLOURS[k], ls="", label=k) for k in COLOURS]
        else:
            handles += [Line2D([], [], marker="x", color="k", ls="", label=f"flips among the {twins} twins")]
            sm = plt.cm.ScalarMappable(cmap="RdYlGn", norm=plt.Normalize(0, 1))
            fig.colorbar(sm, ax=ax, label="capture probability (shot + twins)")
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1), framealpha=0.8)
        fig.tight_layout()
        png = a.out_dir / f"map_{R:g}m.png"
        fig.savefig(png, dpi=100)
        plt.close(fig)
        print(f"plot_map: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
