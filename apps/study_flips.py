#!/usr/bin/env python3
"""Verdict flips against perturbed twins (issue 14, D3): which shots of a capture map change verdict
under a 1 mm move of the target, a 1e-6 relative change of the launch speeds or a halved step, and
which part of the capture criterion (capture.h) decides the flip.

    PYTHONPATH=build/bindings python3 apps/study_flips.py MAP_DIR [MAP_DIR ...] --out OUT [--jobs 2]
        [--only-flips]   only the points map.csv marks as flipping (and their grid neighbours)

Reads each map's map.csv (`netcatch shoot map ... --out MAP_DIR`: the target's launch position per
point, x0_m..z0_m) and config.resolved.yaml, shoots each point again (the base shot) and its twins:
  dy+, dy-, dz+, dz-   the target 1 mm along the map's offset / height directions
  speed                launch.speed and launch.corner_speed x (1 + 1e-6)
  step                 solver.fixed_step and contact.step_fraction halved
and writes OUT/twins.csv (one row per shot: point, twin, outcome, contact_held, enclosure_depth,
contact_time, first contact, judgement time, last contact time before it) and OUT/flips.json (per
point and map: how many twins disagree with the base shot, where (rim: a grid neighbour's base outcome
differs, else interior) and which part of the criterion differs between the shot and each disagreeing
twin: `contact` (one never touches), `hold` (contact_held differs), `depth` (both held, enclosure_depth
on either side of capture.enclosure_margin)). twins.csv's hold_fraction is the share of the hold window's
output times with contact (the criterion needs all of them); flips.json's alternative_hold counts the
flips a tolerant hold (>= 80 % of them, the enclosure unchanged) would leave.
"""
import argparse
import csv
import json
import math
import sys
from multiprocessing import Pool
from pathlib import Path

import yaml

TWINS = ["base", "dy+", "dy-", "dz+", "dz-", "speed", "step"]
MOVE = 1e-3  # m
ALT_HOLD = 0.8  # share of the hold window's samples in contact, for the alternative criterion


def shoot(job):
    import netcatch  # in the worker
    cfg_path, ov = job
    r = netcatch.shoot(cfg_path, overrides=ov)
    v = r["verdict"]
    c = r["contacts"]
    t_last = -1.0
    for t, n in zip(c["t"], c["num_contacts"]):
        if n > 0 and t <= v["window_end"] + 1e-12:
            t_last = float(t)
    # The share of the hold window's output times with contact (the criterion asks for all of them).
    hold = yaml.safe_load(r["config_yaml"])["capture"]["hold_time"]
    win = [n > 0 for t, n in zip(c["t"], c["num_contacts"])
           if v["window_end"] - hold - 1e-12 <= t <= v["window_end"] + 1e-12]
    hold_fraction = sum(win) / len(win) if win and v["first_contact_time"] >= 0 else 0.0
    return {"outcome": v["outcome"], "contact_held": int(bool(v["contact_held"])),
            "enclosure_depth": v["enclosure_depth"] if v["first_contact_time"] >= 0 else math.nan,
            "contact_time": v["contact_time"], "first_contact": v["first_contact_time"],
            "window_end": v["window_end"], "last_contact": t_last, "hold_fraction": hold_fraction,
            "fixed_step": r["stats"].get("fixed_step", math.nan), "status": r["status"]["status"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("maps", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only-flips", action="store_true")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    points, jobs = [], []
    for m in a.maps:
        m = Path(m)
        mj = json.loads((m / "map.json").read_text())
        cfg_file = str(m / "config.resolved.yaml")
        cfg = yaml.safe_load(Path(cfg_file).read_text())
        e_y, e_z = mj["frame"]["offset_direction"], mj["frame"]["height_direction"]
        rows = list(csv.DictReader(open(m / "map.csv")))
        key = lambda r: (float(r["range_m"]), round(float(r["offset_m"]), 9), round(float(r["height_m"]), 9))
        by = {key(r): r for r in rows}
        offs = sorted({k[1] for k in by})
        hts = sorted({k[2] for k in by})

        def neighbours(k):
            i, j = offs.index(k[1]), hts.index(k[2])
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                if 0 <= i + di < len(offs) and 0 <= j + dj < len(hts):
                    n = (k[0], offs[i + di], hts[j + dj])
                    if n in by:
                        yield n

        chosen = set(by)
        if a.only_flips:
            chosen = {k for k, r in by.items() if r["flips"] == "yes"}
            chosen |= {n for k in list(chosen) for n in neighbours(k)}
        # The speed and step twins scale the launch keys and the contact step as resolved.
        speed, corner = cfg["launch"]["speed"], cfg["launch"]["corner_speed"]
        frac = cfg.get("contact", {}).get("step_fraction", 0.1)
        for k in sorted(chosen):
            r = by[k]
            rim = any(by[n]["outcome"] != r["outcome"] for n in neighbours(k))
            p0 = [float(r["x0_m"]), float(r["y0_m"]), float(r["z0_m"])]
            pt = {"map": str(m), "range_m": k[0], "offset_m": k[1], "height_m": k[2], "rim": rim,
                  "map_outcome": r["outcome"], "map_flips": r["flips"], "capture_probability": r["capture_probability"]}
            points.append(pt)
            for tw in TWINS:
                ov = {"target.position": p0, "output.nodes": False}
                if tw in ("dy+", "dy-", "dz+", "dz-"):
                    e = e_y if tw[1] == "y" else e_z
                    s = MOVE if tw[2] == "+" else -MOVE
                    ov["target.position"] = [p0[i] + s * e[i] for i in range(3)]
                elif tw == "speed":
                    ov["launch.speed"] = speed * (1 + 1e-6)
                    ov["launch.corner_speed"] = corner * (1 + 1e-6)
                elif tw == "step":
                    ov["contact.step_fraction"] = frac / 2
                    ov["solver.fixed_step"] = "HALF"  # filled in after the base shot (its auto step)
                jobs.append((len(points) - 1, tw, cfg_file, ov))

    # Base shots first (the step twin needs the base's step).
    base_jobs = [j for j in jobs if j[1] == "base"]
    with Pool(a.jobs) as pool:
        base = pool.map(shoot, [(j[2], j[3]) for j in base_jobs])
        res = {(j[0], "base"): b for j, b in zip(base_jobs, base)}
        rest = [j for j in jobs if j[1] != "base"]
        for j in rest:
            if j[3].get("solver.fixed_step") == "HALF":
                j[3]["solver.fixed_step"] = res[(j[0], "base")]["fixed_step"] / 2
        for j, b in zip(rest, pool.map(shoot, [(j[2], j[3]) for j in rest])):
            res[(j[0], j[1])] = b

    cols = ["map", "range_m", "offset_m", "height_m", "rim", "twin", "outcome", "contact_held", "enclosure_depth",
            "contact_time", "first_contact", "window_end", "last_contact", "hold_fraction", "status"]
    with open(out / "twins.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for i, p in enumerate(points):
            for tw in TWINS:
                r = res[(i, tw)]
                w.writerow([p["map"], p["range_m"], p["offset_m"], p["height_m"], int(p["rim"]), tw] +
                           [r[c] for c in cols[6:]])

    def part(b, t):
        if (b["first_contact"] < 0) != (t["first_contact"] < 0):
            return "contact"
        if b["contact_held"] != t["contact_held"]:
            return "hold"
        return "depth"

    summary = {"points": len(points), "twins": TWINS[1:], "move_m": MOVE, "by_point": []}
    tally = {}
    for i, p in enumerate(points):
        b = res[(i, "base")]
        flips = {tw: part(b, res[(i, tw)]) for tw in TWINS[1:]
                 if (res[(i, tw)]["outcome"] == "captured") != (b["outcome"] == "captured")}
        p2 = dict(p, base_outcome=b["outcome"], base_held=b["contact_held"], base_depth=b["enclosure_depth"],
                  base_contact_time=b["contact_time"], base_last_contact=b["last_contact"],
                  base_window_end=b["window_end"], flips=flips,
                  twins_captured=sum(res[(i, tw)]["outcome"] == "captured" for tw in TWINS[1:]))
        summary["by_point"].append(p2)
        key = f"{p['map']}|{'rim' if p['rim'] else 'interior'}"
        t = tally.setdefault(key, {"points": 0, "flipping_points": 0, "twin_flips": 0, "by_twin": {}, "by_part": {}})
        t["points"] += 1
        t["flipping_points"] += bool(flips)
        t["twin_flips"] += len(flips)
        for tw, pa in flips.items():
            t["by_twin"][tw] = t["by_twin"].get(tw, 0) + 1
            t["by_part"][pa] = t["by_part"].get(pa, 0) + 1
    summary["tally"] = tally
    # The same shots judged with contact at >= ALT_HOLD of the hold window's output times instead of all
    # of them (enclosure unchanged): which flips a tolerant hold would remove, which it would add.
    def alt(r):
        return r["first_contact"] >= 0 and r["hold_fraction"] >= ALT_HOLD and r["enclosure_depth"] >= 0
    alt_flips = alt_points = 0
    for i, p in enumerate(points):
        b = alt(res[(i, "base")])
        k = sum(alt(res[(i, tw)]) != b for tw in TWINS[1:])
        alt_flips += k
        alt_points += k > 0
    summary["alternative_hold"] = {"hold_fraction_at_least": ALT_HOLD, "flipping_points": alt_points,
                                   "twin_flips": alt_flips,
                                   "now_flipping_points": sum(bool(p["flips"]) for p in summary["by_point"]),
                                   "now_twin_flips": sum(len(p["flips"]) for p in summary["by_point"]),
                                   "note": "enclosure_margin taken as 0"}
    print(f"a hold of >= {ALT_HOLD:.0%} of the window's samples instead of all: {alt_points} points flip "
          f"({alt_flips} twin flips) where the criterion has {summary['alternative_hold']['now_flipping_points']} "
          f"({summary['alternative_hold']['now_twin_flips']})")
    (out / "flips.json").write_text(json.dumps(summary, indent=1, default=float))
    for k, t in sorted(tally.items()):
        print(f"{k}: {t['flipping_points']} of {t['points']} points flip ({t['twin_flips']} twin flips); "
              f"by twin {t['by_twin']}; by part {t['by_part']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
