"""Regression tests of `netcatch run` and `netcatch batch` (the pursuit loop, issue 4).

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions test_<group>_*:
    cli.pursuit_bad    bad scenarios: exit 2, a message naming the key, no output folder
    cli.pursuit_run    a short run: files, named columns, same seed => identical logs, other seed differs
    cli.pursuit_batch  a small batch: summary.json fields, Wilson interval, seeds base + i

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_pursuit_cli.py -q
"""

import csv
import json
import math
import subprocess
from pathlib import Path

import pytest

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
LOGS = ("pursuers.csv", "target.csv", "estimates.csv", "inputs.csv", "messages.csv", "events.csv", "log.npz")


def run(cmd, *args, timeout=600):
    return subprocess.run([netcatch_bin(), cmd, *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def sets(*pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


# A short paper_sim: 8 s, capture armed at 4 s.
SHORT = sets("duration=8", 'modes.commands=["0 search", "1 surround", "4 capture"]')


BAD_CASES = [
    # (id, overrides, text the message must contain)
    ("rate_mismatch", ["rates.physics_hz=333"], "rates.physics_hz"),
    ("estimation_rate", ["rates.estimation_hz=15"], "rates.control_hz"),
    ("unknown_key", ["formation.radiuss=3"], "formation.radiuss"),
    ("bad_mode", ['modes.commands=["0 dance"]'], "modes.commands[0]"),
    ("bad_pursuer_index", ['modes.commands=["0 hold 7"]'], "modes.commands[0]"),
    ("negative_radius", ["formation.radius=-1"], "formation.radius"),
    ("bad_motion", ["target.motion=zigzag"], "target.motion"),
    ("full_net_bad_mesh", ["scorer.kind=full_net", "scorer.mesh=meshes/nope.obj"], "scorer.mesh"),
    ("full_net_bad_contact", ["scorer.kind=full_net", "scorer.contact.frequency=-5"], "scorer.contact.frequency"),
    ("bad_scorer", ["scorer.kind=oracle"], "scorer.kind"),
    ("missing_waypoints", ["target.motion=waypoints", "target.waypoints_file=/nonexistent/w.csv"],
     "target.waypoints_file"),
    ("weak_vehicle", ["pursuers.vehicle.max_thrust=50"], "pursuers.vehicle.max_thrust"),
    ("bad_inertia", ["pursuers.vehicle.inertia=[0.1, 0.1, 0.5]"], "pursuers.vehicle.inertia"),
    ("bad_comms", ["comms.topology=listed", "comms.neighbours=[[1]]"], "comms.neighbours"),
    ("bad_compare", ['output.compare_estimators=["kalman"]'], "output.compare_estimators"),
    ("missing_net", ["fire.table=none", "fire.net_scenario=nets/nope.yaml"], "fire.net_scenario"),
    ("missing_table", ["fire.table=envelope/nope.json"], "fire.table"),
    ("table_for_other_gun", ["gun.pitch_deg=30"], "fire.table"),
    ("wrong_type", ["duration=long"], "duration"),
]


@pytest.mark.parametrize("case_id,overrides,must", BAD_CASES, ids=[c[0] for c in BAD_CASES])
@pytest.mark.parametrize("cmd", ["run", "batch"])
def test_pursuit_bad_scenario(tmp_path, cmd, case_id, overrides, must):
    out = tmp_path / "out"
    extra = ["--trials", "2"] if cmd == "batch" else []
    r = run(cmd, "paper_sim", *sets(*overrides), "--out", out, *extra)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert must in r.stderr, r.stderr
    assert not out.exists(), "a bad scenario must leave no output folder"


def test_pursuit_bad_missing_scenario(tmp_path):
    r = run("run", tmp_path / "nope.yaml", "--out", tmp_path / "out")
    assert r.returncode == 2 and "nope.yaml" in r.stderr
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def pursuit_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("pursuit")
    a, b, c = base / "a", base / "b", base / "c"
    ra = run("run", "paper_sim", *SHORT, "--seed", 5, "--out", a, "--no-plots")
    rb = run("run", "paper_sim", *SHORT, "--seed", 5, "--out", b, "--no-plots")
    rc = run("run", "paper_sim", *SHORT, "--seed", 6, "--out", c, "--no-plots")
    return ra, rb, rc, a, b, c


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_pursuit_run_exit_and_files(pursuit_runs):
    ra, _, _, a, _, _ = pursuit_runs
    assert ra.returncode == 0, ra.stderr
    for f in ("config.resolved.yaml", "seed.txt", "summary.json", "timing.json") + LOGS:
        assert (a / f).is_file(), f
    assert (a / "seed.txt").read_text().strip() == "5"
    s = json.loads((a / "summary.json").read_text())
    assert s["status"]["status"] == "complete"
    assert s["scorer"] == "full_net" and "full net + contact" in s["scorer_note"]  # paper_sim's default
    assert s["estimators"] == ["stt", "plkf", "ckf"]
    assert s["comms"]["bytes_per_message"] > 0 and s["comms"]["messages_delivered"] > 0


def test_pursuit_run_named_columns(pursuit_runs):
    a = pursuit_runs[3]
    head, rows = read_csv(a / "pursuers.csv")
    for col in ("t", "pursuer", "mode", "px", "qw", "thrust_cmd", "ax_des", "gimbal_error", "capturable_est",
                "capturable_true", "armed"):
        assert col in head
    assert {int(float(r[head.index("pursuer")])) for r in rows} == {0, 1, 2, 3}
    g = [float(r[head.index("gimbal_error")]) for r in rows if float(r[0]) > 4]
    assert max(g) < math.radians(10), "the gimbal keeps the target within 10 deg once tracking"
    head, rows = read_csv(a / "estimates.csv")
    assert {"estimator", "err_p", "err_v", "initialised"} <= set(head)
    assert {int(float(r[head.index("estimator")])) for r in rows} == {0, 1, 2}
    head, rows = read_csv(a / "inputs.csv")
    assert {"valid", "gx", "gy", "gz", "px", "received"} <= set(head)
    gx, gy, gz = (head.index(k) for k in ("gx", "gy", "gz"))
    for r in rows:
        if float(r[head.index("valid")]):
            assert abs(math.sqrt(float(r[gx]) ** 2 + float(r[gy]) ** 2 + float(r[gz]) ** 2) - 1) < 1e-9
    head, rows = read_csv(a / "messages.csv")
    assert {"receiver", "sender", "x_px", "bytes"} <= set(head) and rows


def test_pursuit_run_same_seed_identical_logs(pursuit_runs):
    ra, rb, rc, a, b, c = pursuit_runs
    assert ra.returncode == rb.returncode == rc.returncode == 0
    for f in LOGS + ("summary.json", "config.resolved.yaml"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f"{f} differs between two runs with seed 5"
    assert (a / "inputs.csv").read_bytes() != (c / "inputs.csv").read_bytes(), "seed 6 must draw other noise"


def test_pursuit_run_reproducible_from_resolved_config(pursuit_runs, tmp_path):
    a = pursuit_runs[3]
    r = run("run", a / "config.resolved.yaml", "--out", tmp_path / "again", "--no-plots")
    assert r.returncode == 0, r.stderr
    for f in ("pursuers.csv", "estimates.csv", "events.csv"):
        assert (a / f).read_bytes() == (tmp_path / "again" / f).read_bytes(), f


def test_pursuit_run_plot(pursuit_runs, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("numpy")
    a = pursuit_runs[3]
    png = tmp_path / "fig5.png"
    r = subprocess.run(["python3", str(REPO / "apps" / "plot_pursuit.py"), str(a), "--png", str(png)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 20000


def test_pursuit_batch_summary(tmp_path):
    out = tmp_path / "batch"
    r = run("batch", "paper_sim", *SHORT, "--trials", 6, "--jobs", 2, "--seed", 40, "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    for k in ("trials", "captures", "capture_rate", "ci_low", "ci_high", "failed_trials", "per_trial"):
        assert k in s
    assert s["trials"] == 6 and s["failed_trials"] == 0 and len(s["per_trial"]) == 6
    assert [row["seed"] for row in s["per_trial"]] == list(range(40, 46))
    k, n = s["captures"], s["valid_trials"]
    assert s["capture_rate"] == pytest.approx(k / n)
    z = 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert s["ci_low"] == pytest.approx(max(0, centre - half), abs=1e-12)
    assert s["ci_high"] == pytest.approx(min(1, centre + half), abs=1e-12)
    assert "capture rate" in r.stdout and "full_net" in r.stdout
    # Every verdict counted (issue 14): the counts are the per-trial verdicts', they add up to the
    # completed trials, and each interval is the Wilson interval of its count.
    o = s["outcomes"]
    verdicts = [row["verdict"] for row in s["per_trial"] if row["status"] == "complete"]
    for name in ("captured", "grazed", "missed", "none"):
        c = o[name]["count"]
        assert c == verdicts.count(name), (name, o, verdicts)
        q = c / n
        centre = (q + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(q * (1 - q) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        assert o[name]["ci"] == pytest.approx([max(0, centre - half), min(1, centre + half)], abs=1e-12)
        assert o[name]["share"] == pytest.approx(q)
    assert sum(o[name]["count"] for name in ("captured", "grazed", "missed", "none")) == n
    assert o["captured"]["count"] == k and "grazed" in r.stdout and "missed" in r.stdout
    # Trial i of the batch is the run with seed base + i.
    one = tmp_path / "one"
    r1 = run("run", "paper_sim", *SHORT, "--seed", 42, "--out", one, "--no-plots")
    v = json.loads((one / "summary.json").read_text())
    row = s["per_trial"][2]
    assert row["verdict"] == v["verdict"] and row["shots_fired"] == v["shots_fired"]


def test_pursuit_batch_full_net_smoke(tmp_path):
    # The same seeds scored by the envelope and by the full net: the fire decision does not depend on
    # the scorer, so every trial fires its first shot at the same time; the full-net verdicts carry
    # the physics' evidence (first contact or none) in the events of a run.
    env, full = tmp_path / "env", tmp_path / "full"
    common = ["--trials", 4, "--jobs", 2, "--seed", 60]
    r1 = run("batch", "paper_sim", *SHORT, "--set", "scorer.kind=envelope", *common, "--out", env)
    r2 = run("batch", "paper_sim", *SHORT, "--set", "scorer.kind=full_net", *common, "--out", full)
    assert r1.returncode == 0 and r2.returncode == 0, (r1.stderr, r2.stderr)
    a = json.loads((env / "summary.json").read_text())
    b = json.loads((full / "summary.json").read_text())
    assert a["scorer"] == "envelope" and b["scorer"] == "full_net"
    assert b["failed_trials"] == 0
    fired = [row["t_first_fire"] for row in b["per_trial"]]
    assert fired == [row["t_first_fire"] for row in a["per_trial"]]
    assert any(t is not None and t > 0 for t in fired), "some trial must fire"
    assert all(row["verdict"] in ("captured", "grazed", "missed", "none") for row in b["per_trial"])
    one = tmp_path / "one"
    r = run("run", "paper_sim", *SHORT, "--seed", 60, "--out", one, "--no-plots")
    assert r.returncode == 0, r.stderr
    with open(one / "events.csv") as f:
        verdicts = [row for row in csv.reader(f) if len(row) > 2 and row[2] == "verdict"]
    assert verdicts and all("scorer full_net" in v[3] and ("first contact" in v[3] or "no contact" in v[3])
                            for v in verdicts)
    assert json.loads((one / "summary.json").read_text())["verdict"] == b["per_trial"][0]["verdict"]


def test_pursuit_batch_failing_trials_are_recorded(tmp_path):
    # A motor lag far below the physics step makes RK4 diverge: every trial ends non_finite; the
    # batch survives, records each status and exits 3 with its summary written.
    out = tmp_path / "batch"
    r = run("batch", "paper_sim", *SHORT, "--set", "pursuers.vehicle.motor_time_constant=0.0002",
            "--trials", 3, "--jobs", 2, "--out", out)
    assert r.returncode == 3, (r.returncode, r.stderr)
    s = json.loads((out / "summary.json").read_text())
    assert s["failed_trials"] == 3 and s["valid_trials"] == 0
    assert all(row["status"] == "non_finite" and row["message"] for row in s["per_trial"])
    one = tmp_path / "one"
    r1 = run("run", "paper_sim", *SHORT, "--set", "pursuers.vehicle.motor_time_constant=0.0002", "--out", one,
             "--no-plots")
    assert r1.returncode == 3
    assert json.loads((one / "summary.json").read_text())["status"]["status"] == "non_finite"
    assert (one / "pursuers.csv").is_file(), "the partial logs are kept"
