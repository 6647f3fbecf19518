#!/usr/bin/env python3
"""Draw a net shot written by `netcatch net` or `netcatch shoot`: the net at a few instants, side
view (x-z) and front view (y-z), with the corner-mass trajectories; for a shot at a target
(`netcatch shoot`, OUT_DIR/target.csv present) also the target's outline at those instants, its
verdict, and the instants that decide it (launch, first contact, the verdict).

    python3 apps/plot_net.py OUT_DIR [--png FILE] [--times 0,0.05,0.1,0.2,0.4]

Reads OUT_DIR/nodes.npz (t, positions, threads) and, for a shot, target.csv, verdict.json and
config.resolved.yaml (target.mesh); writes OUT_DIR/net.png (`net`) or OUT_DIR/shot.png (`shoot`;
`netcatch shoot` draws it itself unless --no-plots). --times defaults to 0, 0.05, 0.1, 0.2, 0.4 s
for a free flight and to launch, 0.1 s before first contact, first contact and the verdict for a
shot (0, 0.1, 0.2, 0.3 s and the end when it missed).
"""
import argparse
import json
import os
import pathlib
import sys

import numpy as np


def mesh_vertices(out_dir: pathlib.Path):
    """The target mesh's vertices (body frame, m) from config.resolved.yaml's target.mesh, or None."""
    try:
        import yaml

        mesh = yaml.safe_load((out_dir / "config.resolved.yaml").read_text())["target"]["mesh"]
    except Exception:  # no pyyaml, no config: the target is drawn as a marker
        return None
    here = pathlib.Path(__file__).resolve().parent
    roots = [pathlib.Path(os.environ["NETCATCH_DATA_DIR"])] if os.environ.get("NETCATCH_DATA_DIR") else []
    roots += [pathlib.Path.cwd(), here.parent / "data", here.parent / "share" / "netcatch"]
    for root in roots:
        p = pathlib.Path(mesh) if os.path.isabs(mesh) else root / mesh
        if p.is_file() and p.suffix.lower() == ".obj":
            v = [list(map(float, line.split()[1:4])) for line in p.read_text().splitlines() if line.startswith("v ")]
            return np.array(v) if v else None
    return None


def rotation(q):
    """Body -> world rotation of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path)
    ap.add_argument("--png", type=pathlib.Path, default=None)
    ap.add_argument("--times", default=None, help="instants to draw, s (comma-separated)")
    a = ap.parse_args()
    npz = a.out_dir / "nodes.npz"
    if not npz.is_file():
        print(f"plot_net: {npz} not found (run with output.nodes: true)", file=sys.stderr)
        return 2
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection
    except ImportError:
        print("plot_net: matplotlib is not installed (pip install matplotlib)", file=sys.stderr)
        return 2
    d = np.load(npz)
    t, pos, threads = d["t"], d["positions"], d["threads"]
    n = pos.shape[1]
    corners = np.arange(n - 4, n)

    # A shot at a target: its path, verdict and outline.
    shot = (a.out_dir / "target.csv").is_file()
    verdict, target = {}, None
    if shot:
        target = np.genfromtxt(a.out_dir / "target.csv", delimiter=",", names=True)
        vpath = a.out_dir / "verdict.json"
        verdict = json.loads(vpath.read_text()) if vpath.is_file() else {}
    if a.times is not None:
        wanted = [float(x) for x in a.times.split(",") if x.strip()]
    elif shot and verdict.get("first_contact_time", -1) >= 0:
        tc = verdict["first_contact_time"]
        wanted = [0.0, max(0.0, tc - 0.1), tc, verdict.get("window_end", t[-1])]
    elif shot:
        wanted = [0.0, 0.1, 0.2, 0.3, float(t[-1])]
    else:
        wanted = [0, 0.05, 0.1, 0.2, 0.4]
    frames = sorted({int(np.argmin(np.abs(t - w))) for w in wanted if w <= t[-1] + 1e-12})
    fig, (side, front) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [2.2, 1]})
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(frames)))
    verts = mesh_vertices(a.out_dir) if shot else None
    for colour, k in zip(colours, frames):
        p = pos[k]
        for ax, (i, j) in ((side, (0, 2)), (front, (1, 2))):
            segs = np.stack([p[threads[:, 0]][:, [i, j]], p[threads[:, 1]][:, [i, j]]], axis=1)
            ax.add_collection(LineCollection(segs, colors=[colour], linewidths=0.4))
            ax.plot(p[corners, i], p[corners, j], "o", color=colour, ms=3)
        side.annotate(f"{t[k]:.2f} s", (p[:, 0].mean(), p[:, 2].max() + 0.1), ha="center", fontsize=8, color=colour)
        if shot:
            kt = int(np.argmin(np.abs(target["t"] - t[k])))
            c = np.array([target["x"][kt], target["y"][kt], target["z"][kt]])
            if verts is not None:
                R = rotation([target["qw"][kt], target["qx"][kt], target["qy"][kt], target["qz"][kt]])
                w = verts @ R.T + c
                side.plot(w[:, 0], w[:, 2], ".", color="crimson", ms=1.5, alpha=0.5)
                front.plot(w[:, 1], w[:, 2], ".", color="crimson", ms=1.5, alpha=0.5)
            side.plot(c[0], c[2], "+", color="crimson", ms=8)
            front.plot(c[1], c[2], "+", color="crimson", ms=8)
    for c in corners:
        side.plot(pos[:, c, 0], pos[:, c, 2], "-", color="0.6", lw=0.6, zorder=0)
        front.plot(pos[:, c, 1], pos[:, c, 2], "-", color="0.6", lw=0.6, zorder=0)
    if shot:
        side.plot(target["x"], target["z"], "-", color="crimson", lw=0.8, zorder=0)
        front.plot(target["y"], target["z"], "-", color="crimson", lw=0.8, zorder=0)
    side.set(xlabel="x (m, launch axis)", ylabel="z (m, up)", title="side view")
    front.set(xlabel="y (m)", ylabel="z (m)", title="front view")
    for ax in (side, front):
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.grid(alpha=0.3)
    if shot:
        title = f"netcatch shoot: {verdict.get('outcome', '?')}"
        if verdict.get("first_contact_time", -1) >= 0:
            title += (f"; first contact {verdict['first_contact_time']:.3f} s, verdict at "
                      f"{verdict.get('window_end', float('nan')):.3f} s, contact held "
                      f"{'yes' if verdict.get('contact_held') else 'no'}")
        title += "; red: the target (+ its centre)"
    else:
        title = f"netcatch net: {n} nodes, {len(threads)} threads"
    fig.suptitle(title + "; grey: corner-mass paths")
    fig.tight_layout()
    png = a.png or (a.out_dir / ("shot.png" if shot else "net.png"))
    fig.savefig(png, dpi=110)
    print(f"plot_net: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
