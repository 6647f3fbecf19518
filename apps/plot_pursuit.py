#!/usr/bin/env python3
"""Pictures of one `netcatch run` in the style of the paper's Fig. 5.

    python3 apps/plot_pursuit.py OUT_DIR [--png FILE]

(a) 3D paths of the pursuers, the true and estimated target; (b) gimbal error: angle between each
camera's optical axis and the true bearing; (c) target position / velocity estimate errors per
pursuer (primary estimator); (d) capturable periods per pursuer (envelope test on the estimate, and
on the truth) with the shots fired. Needs numpy and matplotlib (Agg backend, headless).
"""
import argparse
import csv
import json
import os
import sys

import numpy as np
from plot_common import pyplot


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir")
    ap.add_argument("--png", default=None, help="output file (default OUT_DIR/fig5.png)")
    args = ap.parse_args()
    plt = pyplot("plot_pursuit")
    if plt is None:
        return 1

    def table(name):
        path = os.path.join(args.out_dir, name + ".csv")
        if not os.path.exists(path):
            print(f"plot_pursuit: {path} not found (run netcatch run with output.csv: true)", file=sys.stderr)
            sys.exit(1)
        d = np.genfromtxt(path, delimiter=",", names=True)
        return np.atleast_1d(d)

    P, T, E = table("pursuers"), table("target"), table("estimates")
    with open(os.path.join(args.out_dir, "summary.json")) as f:
        summary = json.load(f)
    fires = []
    with open(os.path.join(args.out_dir, "events.csv")) as f:
        for row in csv.DictReader(f):
            if row["kind"] == "fire":
                fires.append((float(row["t"]), int(row["pursuer"])))
    ids = sorted(set(int(i) for i in P["pursuer"]))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    fig = plt.figure(figsize=(13, 9))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    for i in ids:
        m = P["pursuer"] == i
        ax.plot(P["px"][m], P["py"][m], P["pz"][m], color=colours[i % len(colours)], lw=1, label=f"pursuer {i}")
    ax.plot(T["px"], T["py"], T["pz"], "k-", lw=2, label="target (true)")
    m = (E["estimator"] == 0) & (E["pursuer"] == 0) & (E["initialised"] == 1)
    ax.plot(E["px"][m], E["py"][m], E["pz"][m], "k:", lw=1, label="target (estimate, pursuer 0)")
    for t, i in fires:
        k = np.argmin(np.abs(P["t"] - t) + 1e9 * (P["pursuer"] != i))
        ax.scatter(P["px"][k], P["py"][k], P["pz"][k], marker="*", s=120, color="r")
    ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.set_zlabel("z (m)")
    ax.set_title("(a) 3D paths")
    ax.legend(fontsize=7, loc="upper left")

    ax = fig.add_subplot(2, 2, 2)
    for i in ids:
        m = P["pursuer"] == i
        ax.plot(P["t"][m], np.degrees(P["gimbal_error"][m]), color=colours[i % len(colours)], lw=1, label=f"pursuer {i}")
    ax.set_xlabel("t (s)"); ax.set_ylabel("deg"); ax.set_yscale("log")
    ax.set_title("(b) gimbal error: optical axis vs true bearing")
    ax.legend(fontsize=7)

    ax = fig.add_subplot(2, 2, 3)
    name = summary.get("estimators", ["?"])[0]
    for i in ids:
        m = (E["estimator"] == 0) & (E["pursuer"] == i) & (E["initialised"] == 1)
        c = colours[i % len(colours)]
        ax.plot(E["t"][m], E["err_p"][m], color=c, lw=1, label=f"pursuer {i} position (m)")
        ax.plot(E["t"][m], E["err_v"][m], color=c, lw=1, ls="--", label=f"pursuer {i} velocity (m/s)")
    ax.set_xlabel("t (s)"); ax.set_yscale("log")
    ax.set_title(f"(c) estimate errors ({name})")
    ax.legend(fontsize=6, ncol=2)

    ax = fig.add_subplot(2, 2, 4)
    for i in ids:
        m = P["pursuer"] == i
        t = P["t"][m]
        c = colours[i % len(colours)]
        ax.fill_between(t, i + 0.05, i + 0.05 + 0.4 * P["capturable_est"][m], step="post", color=c, alpha=0.8)
        ax.fill_between(t, i + 0.5, i + 0.5 + 0.4 * P["capturable_true"][m], step="post", color=c, alpha=0.3)
        armed = P["armed"][m] > 0
        if armed.any():
            ax.plot(t[armed], np.full(armed.sum(), i + 0.47), "|", color="k", ms=2)
    for t, i in fires:
        ax.plot([t], [i + 0.45], "r*", ms=12)
    ax.set_yticks([i + 0.45 for i in ids]); ax.set_yticklabels([f"pursuer {i}" for i in ids])
    ax.set_xlabel("t (s)")
    ax.set_title(f"(d) capturable (dark: estimate, light: truth); * fired; verdict {summary['verdict']} "
                 f"(scorer {summary['scorer']})", fontsize=9)
    fig.tight_layout()
    png = args.png or os.path.join(args.out_dir, "fig5.png")
    fig.savefig(png, dpi=110)
    print(f"plot_pursuit: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
