#!/usr/bin/env python3
"""Plot a vision evaluation written by `netcatch vision eval`.

    python3 apps/plot_vision.py OUT_DIR

Reads OUT_DIR/summary.json and OUT_DIR/frames.csv and writes
  OUT_DIR/recall_vs_size.png    recall, precision and detector recall per target size bin (px)
  OUT_DIR/bearing_error.png     bearing error against target size, and its distribution
"""
import argparse
import json
import pathlib
import sys

import numpy as np
from plot_common import pyplot


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path)
    a = ap.parse_args()
    summary_path, frames_path = a.out_dir / "summary.json", a.out_dir / "frames.csv"
    for p in (summary_path, frames_path):
        if not p.is_file():
            print(f"plot_vision: {p} not found (run netcatch vision eval --out {a.out_dir})", file=sys.stderr)
            return 2
    plt = pyplot("plot_vision")
    if plt is None:
        return 2
    summary = json.loads(summary_path.read_text())
    frames = np.genfromtxt(frames_path, delimiter=",", names=True)

    rows = [r for r in summary["per_size"] if r["frames_target_visible"] > 0]
    labels = [f"{r['size_min_px']:.0f}-{r['size_max_px']:.0f}" if r["size_max_px"] else f"{r['size_min_px']:.0f}+"
              for r in rows]
    x = np.arange(len(rows))
    val = lambda k: [np.nan if r[k] is None else r[k] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.bar(x - 0.27, val("recall"), 0.27, label="recall")
    ax.bar(x, val("precision"), 0.27, label="precision")
    ax.bar(x + 0.27, val("detector_recall"), 0.27, label="detector recall (any candidate)")
    for xi, r in zip(x, rows):
        ax.text(xi, 1.01, str(r["frames_target_visible"]), ha="center", fontsize=8)
    ax.set_xticks(x, labels)
    ax.set_ylim(0, 1.1)
    ax.set_xlabel("target size (px, longer side of the truth box); numbers: frames")
    ax.set_title(f"recall {summary['recall']:.3f}, precision {summary['precision']:.3f} "
                 f"({summary['frames']} frames, {summary['resolution'][0]}x{summary['resolution'][1]})")
    ax.axhline(0.95, color="k", lw=0.5, ls="--")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out_dir / "recall_vs_size.png", dpi=120)

    ok = frames["match"] > 0
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    sky = frames["sky"] > 0
    for m, name in ((ok & sky, "sky"), (ok & ~sky, "ground")):
        a1.loglog(frames["target_size_px"][m], frames["bearing_error_rad"][m], ".", ms=3, label=name)
    a1.set_xlabel("target size (px)")
    a1.set_ylabel("bearing error (rad)")
    a1.legend()
    err = frames["bearing_error_rad"][ok]
    a2.hist(err * 1e3, bins=50)
    a2.set_xlabel("bearing error (mrad)")
    a2.set_title(f"median {summary['bearing_error_median_rad'] * 1e3:.2f} mrad, "
                 f"p95 {summary['bearing_error_p95_rad'] * 1e3:.2f} mrad")
    fig.tight_layout()
    fig.savefig(a.out_dir / "bearing_error.png", dpi=120)
    print(f"plot_vision: wrote {a.out_dir / 'recall_vs_size.png'} and {a.out_dir / 'bearing_error.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
