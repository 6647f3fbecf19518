"""The two example studies of issue 12 (deliverable 6) at their CI size (--small), headless:
apps/study_speed_noise.py (capture probability of paper_field against target speed x bearing noise,
full-net verdicts, on a 2-worker LocalCluster) and apps/study_net_design.py (net designs ranked by
the mouth radius at 5 m and by the capture rate in paper_field, serially). Each must write its
tables and picture, and the tables must hold what the study claims. Also apps/study_fire_error.py
(issue 10: the estimate's error where the loop fires) on one trial.
"""
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

import pandas as pd
import netcatch

APPS = Path(__file__).resolve().parents[2] / "apps"


def run_study(name, *args):
    r = subprocess.run([sys.executable, str(APPS / name), "--small", *map(str, args)], capture_output=True,
                       text=True, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return r.stdout


def test_speed_noise_study(tmp_path):
    out = tmp_path / "speed_noise"
    text = run_study("study_speed_noise.py", "--out", out, "--workers", 2)
    res = netcatch.load_sweep(out)
    assert res.grid == {"target.speed": [2.0, 6.0], "sensing.noise_sigma": [0.005, 0.03]}
    assert len(res.trials) == 8 and (res.trials["status"] == "complete").all()
    assert res.timing["engine"] == "LocalCluster(2 processes)"
    cfg = netcatch.resolve_scenario(res.scenario)
    assert cfg["scorer"]["kind"] == "full_net"  # full-net verdicts, the scenario's own scorer
    assert (out / "capture_speed_noise.png").stat().st_size > 5000
    assert "capture_rate" in text and "full-net verdicts" in text


def test_net_design_study(tmp_path):
    out = tmp_path / "net_design"
    run_study("study_net_design.py", "--out", out, "--client", "serial")
    d = pd.read_csv(out / "designs.csv")
    assert len(d) == 2 and set(d["design"]) == {0, 1}
    assert d["r5_m"].map(math.isfinite).all() and (d["r5_m"] > 0).all()
    assert sorted(d["rank_r5"]) in ([1, 2], [1, 1])
    # The capture rates are the sweep's, per design (its grid is the designs' net scenarios).
    res = netcatch.load_sweep(out)
    assert len(res.trials) == 4 and (res.trials["status"] == "complete").all()
    for _, row in d.iterrows():
        p = res.points.iloc[int(row["design"])]
        assert Path(p["fire.net_scenario"]).name == f"design_{int(row['design'])}.yaml"
        assert (row["captures"], row["valid"]) == (p["captures"], p["valid"])
    # The two designs really fly different nets: their mouth radii differ.
    assert d["r5_m"].nunique() == 2
    assert (out / "net_design.png").stat().st_size > 5000


@pytest.mark.skipif(not os.environ.get("NETCATCH_CLI"), reason="needs the netcatch CLI (NETCATCH_CLI)")
def test_fire_error_study(tmp_path):
    """apps/study_fire_error.py (issue 10) on one paper_field trial: every fire is a row, and the
    frame it rebuilds in Python puts the estimate and the truth where the C++ decision had them
    (summary.json's estimate_in_shooter_frame / truth_in_shooter_frame), so its errors are in S."""
    import json
    out = tmp_path / "fire_error"
    r = subprocess.run([sys.executable, str(APPS / "study_fire_error.py"), "--out", str(out), "--cli",
                        os.environ["NETCATCH_CLI"], "--jobs", "1", "--runs", "pf=paper_field:5000-5000"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    rows = pd.read_csv(out / "fires.csv")
    run = out / "pf" / "5000"
    shots = json.loads((run / "summary.json").read_text())["shots"]
    events = pd.read_csv(run / "events.csv")
    assert len(rows) == (events["kind"] == "fire").sum() == len(shots) >= 1
    for _, row in rows.iterrows():
        s = next(s for s in shots if abs(s["t_fire"] - row["t"]) < 1e-9 and s["shooter"] == row["pursuer"])
        est = [row["est_x_S"], row["est_y_S"], row["est_z_S"]]
        tru = [row["x_S"], row["y_S"], row["z_S"]]
        assert max(abs(a - b) for a, b in zip(est, s["estimate_in_shooter_frame"])) < 1e-9
        assert max(abs(a - b) for a, b in zip(tru, s["truth_in_shooter_frame"])) < 1e-9
        assert [row["e_x"], row["e_y"], row["e_z"]] == pytest.approx([a - b for a, b in zip(est, tru)], abs=1e-12)
        assert 0 <= row["age"] < 0.1 + 1e-9  # the held estimate: estimation at 10 Hz
        assert row["verdict"] == s["verdict"]
    res = json.loads((out / "summary.json").read_text())
    assert res["max_check_m"] < 1e-9 and res["pooled"]["fires"] == len(rows)
    c = res["candidates_m"]
    # |e_lat . u| <= |e_lat| for every direction u: the radial quantile cannot exceed the bound's.
    assert c["state_margin"] < c["radial"] <= c["bound"]
