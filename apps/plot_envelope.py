#!/usr/bin/env python3
"""Picture of an envelope validation: `python3 apps/plot_envelope.py OUT_DIR` (written by
`netcatch envelope validate --out OUT_DIR`) -> OUT_DIR/envelope.png.

Left: a side slice (|y_S| < 0.5 m) of the draw in the shooter frame S, each target at its position
at launch coloured by the full-net verdict, with the corner tracks of the table (at the grid's
centre conditions) as lines. Right: the same slice marked by what each envelope variant decided."""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main(out):
    d = np.genfromtxt(os.path.join(out, "draws.csv"), delimiter=",", names=True)
    c = np.genfromtxt(os.path.join(out, "corners_S.csv"), delimiter=",", names=True)
    sl = np.abs(d["y_S"]) < 0.5
    fig, ax = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    colours = {0: ("#bbbbbb", "missed"), 1: ("#f5a623", "grazed"), 2: ("#2a9d2a", "captured")}
    for k, (col, name) in colours.items():
        m = sl & (d["truth"] == k)
        ax[0].scatter(d["x_S"][m], d["z_S"][m], s=10 if k == 0 else 22, c=col, label=f"truth: {name}", zorder=3)
    for i in range(4):
        ax[0].plot(c[f"c{i}_x"], c[f"c{i}_z"], "-", lw=1, color="#1f4e9c", alpha=0.7,
                   label="corner tracks (table)" if i == 0 else None)
    ax[0].set_title("full net + contact verdict (slice |y_S| < 0.5 m)")
    ax[0].set_xlabel("x_S (m, along the gun axis)")
    ax[0].set_ylabel("z_S (m)")
    ax[0].legend(loc="lower left", fontsize=8)
    truth = d["truth"] == 2
    for name, col, mk, off in (("fire_static", "#d62728", "s", 0.0), ("fire_tof_corners", "#9467bd", "^", 0.0),
                               ("fire_tof", "#2a9d2a", "o", 0.0)):
        m = sl & (d[name] > 0)
        ax[1].scatter(d["x_S"][m], d["z_S"][m] + off, s=16, facecolors="none", edgecolors=col, marker=mk,
                      label=name.replace("fire_", "fires: "))
    m = sl & truth
    ax[1].scatter(d["x_S"][m], d["z_S"][m], s=6, c="k", label="truth: captured", zorder=4)
    ax[1].set_title("envelope decisions on the same slice")
    ax[1].set_xlabel("x_S (m)")
    ax[1].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "envelope.png"), dpi=110)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
