"""Aiming and capture maps (issue 14; label `regression`).

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions test_<group>_*:
    cli.aim        `netcatch shoot --aim R`: the target is put where the net's centre is when it first
                   reaches range R, checked against the centre of mass of the knots computed here from
                   `netcatch net`'s nodes.npz (the same free flight); a moving target starts where it
                   must be to be there then; --aim beyond the reach or <= 0: exit 2 naming --aim,
                   nothing written
    cli.map_bad    `netcatch shoot map` bad grids (zero points, reversed, not numbers, beyond the reach,
                   missing): exit 2 naming the flag, nothing written
    cli.map_good   a small map: its files and columns; each point's position is the aim point plus its
                   offset; the centre point's verdict is the verdict of `netcatch shoot --aim R`; --jobs 1
                   and 2 give byte-identical tables; perturbed twins are counted consistently and
                   reproducibly; the captured radius follows from the table
    cli.warnings   suspicious but legal input: corner masses slower than the knots, split damping
                   outside symplectic Euler, a target out of reach, auto-fire armed on the static
                   test: one warning line on stderr, exit 0
    cli.replay     `netcatch envelope replay DIR --draw N`: every draw of a small validation reruns to
                   the verdict and first contact draws.csv recorded (its inputs are all in the row), the
                   truth codes mean what the README says (verdict.json's words); bad --draw, a folder
                   that is not a validation, another table: exit 2 naming it, nothing written

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_map_cli.py -q
"""

import csv
import json
import math

import numpy as np
import pytest

from cli_common import REPO, nc

MAP_COLS = ["range_m", "offset_m", "height_m", "x_m", "y_m", "z_m", "x0_m", "y0_m", "z0_m", "t_arrival_s",
            "outcome", "first_contact_s", "contact_held", "enclosure_depth_m", "contact_time_s", "twins",
            "twins_captured", "capture_probability", "flips", "status", "max_penetration_m", "pierced_queries"]
RANGE_COLS = ["range_m", "t_arrival_s", "aim_x_m", "aim_y_m", "aim_z_m", "aim_lateral_m", "aim_drop_m", "points",
              "captured", "grazed", "missed", "flips", "captured_radius_m", "radius_is_lower_bound",
              "nearest_uncaptured_m", "farthest_captured_m"]


def read_rows(path):
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        return r.fieldnames, list(r)


def resolved_target_position(folder):
    for line in (folder / "config.resolved.yaml").read_text().splitlines():
        if line.strip().startswith("position:"):
            return [float(x) for x in line.split("[", 1)[1].rstrip("]").split(",")]
    raise AssertionError("no target.position in config.resolved.yaml")


# The maps of cli.map_good fly the drag-free shot (shoot_drag_free.yaml): what they check (the files,
# the grid's positions, --jobs, the twins, the radius from the table) does not depend on the net, and
# its shots cost less than half of the default net's in air (a 6-point map: 2.4 against 5.4 s of CPU).
# At 7 m its +-0.5 m points miss, so the captured radius is computed with an uncaptured point (the air
# net captures all six). cli.aim keeps the default net.
SCENARIOS = REPO / "data" / "scenarios"
DRAG_FREE_SHOT = SCENARIOS / "shoot_drag_free.yaml"


# ----------------------------------------------------------------------------------------------
def centre_path(tmp_path_factory, *config):
    """`netcatch net` with a shoot scenario's net, launch and output rate: the free flight the shoot
    command aims with (shoot_default.yaml = net_default.yaml + output.rate_hz 200 + the target;
    shoot_drag_free.yaml = net_drag_free.yaml + the same)."""
    out = tmp_path_factory.mktemp("net") / "free"
    r = nc("net", *config, "--set", "output.rate_hz=200", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    d = np.load(out / "nodes.npz")
    t, pos, m = d["t"], d["positions"], d["masses"]
    knots = pos.shape[1] - 4  # the last four nodes are the corner masses
    c = (pos[:, :knots, :] * m[None, :knots, None]).sum(axis=1) / m[:knots].sum()
    return t, c


@pytest.fixture(scope="module")
def free_flight(tmp_path_factory):
    return centre_path(tmp_path_factory)  # the default shot's (net_default.yaml)


@pytest.fixture(scope="module")
def free_flight_drag_free(tmp_path_factory):
    return centre_path(tmp_path_factory, SCENARIOS / "net_drag_free.yaml")


def centre_at(free_flight, R):
    """First arrival of the knots' centre of mass at x = R (the default gun fires along +x from the origin)."""
    t, c = free_flight
    k = int(np.argmax((c[:-1, 0] < R) & (c[1:, 0] >= R))) + 1
    f = (R - c[k - 1, 0]) / (c[k, 0] - c[k - 1, 0])
    return t[k - 1] + f * (t[k] - t[k - 1]), c[k - 1] + f * (c[k] - c[k - 1])


def test_aim_puts_a_hovering_target_on_the_centre_path(free_flight, tmp_path):
    out = tmp_path / "aim6"
    r = nc("shoot", "--aim", 6, "--no-plots", "--out", out)
    assert r.returncode == 0, r.stderr
    t6, c6 = centre_at(free_flight, 6.0)
    assert np.allclose(resolved_target_position(out), c6, rtol=0, atol=1e-9), (resolved_target_position(out), c6)
    assert 0.30 < t6 < 0.33  # 6 m at 19-20 m/s: the default net in air, 0.314 s (2026-12-25; the drag-free net 0.30 s)
    # The report: the centre's path with its drop, and the line of the aim.
    assert "--aim 6 m" in r.stdout and "drop_m" in r.stdout and "reach" in r.stdout, r.stdout
    v = json.loads((out / "verdict.json").read_text())
    assert v["outcome"] == "captured", v  # a hovering Mavic on the centre's path at 6 m is caught


def test_aim_moving_target_starts_where_it_must(free_flight, tmp_path):
    out = tmp_path / "aim5v"
    r = nc("shoot", "--aim", 5, "--set", "target.velocity=[0, 2.0, 0.5]", "--set", "target.acceleration=[0, 0, 1.0]",
           "--no-plots", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    t5, c5 = centre_at(free_flight, 5.0)
    p0 = np.array(resolved_target_position(out))
    at_arrival = p0 + np.array([0, 2.0, 0.5]) * t5 + 0.5 * np.array([0, 0, 1.0]) * t5 ** 2
    assert np.allclose(at_arrival, c5, rtol=0, atol=1e-9), (at_arrival, c5)
    # The target's logged path passes there too (target.csv, kinematic), to the output sampling.
    rows = np.genfromtxt(out / "target.csv", delimiter=",", names=True)
    k = int(np.argmin(np.abs(rows["t"] - t5)))
    assert abs(rows["y"][k] - (p0[1] + 2.0 * rows["t"][k])) < 1e-9


@pytest.mark.parametrize("aim", ["30", "-1", "0"])
def test_aim_beyond_reach_exits_2(tmp_path, aim):
    out = tmp_path / "out" / "shot"
    r = nc("shoot", f"--aim={aim}", "--out", out)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "--aim" in r.stderr and ("reach" in r.stderr or "> 0" in r.stderr), r.stderr
    assert not out.exists() and not out.parent.exists(), "bad input must leave no output folder"


# ----------------------------------------------------------------------------------------------
BAD_GRIDS = [
    ("zero_points", ["--range", "4:8:0", "--offset", "0"], "--range"),
    ("reversed_range", ["--range", "8:4:3", "--offset", "0"], "--range"),
    ("reversed_offset", ["--range", "6", "--offset", "0.5:-0.5:3"], "--offset"),
    ("not_a_number", ["--range", "6", "--offset", "a:b:3"], "--offset"),
    ("fraction_of_points", ["--range", "6", "--offset", "0", "--height", "0:1:2.5"], "--height"),
    ("one_point_two_values", ["--range", "4:8:1", "--offset", "0"], "--range"),
    ("beyond_reach", ["--range", "6:40:2", "--offset", "0"], "--range"),
    ("range_not_positive", ["--range", "0", "--offset", "0"], "--range"),
    ("negative_twins", ["--range", "6", "--offset", "0", "--perturb", "-1"], "--perturb"),
    ("no_jobs", ["--range", "6", "--offset", "0", "--jobs", "0"], "--jobs"),
    ("missing_offset", ["--range", "6"], "--offset"),
    ("bad_key", ["--range", "6", "--offset", "0", "--set", "target.positon=[1,2,3]"], "target.positon"),
]


@pytest.mark.parametrize("case_id,args,must", BAD_GRIDS, ids=[b[0] for b in BAD_GRIDS])
def test_map_bad_grid(tmp_path, case_id, args, must):
    out = tmp_path / "out" / "map"
    r = nc("shoot", "map", *args, "--out", out)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert must in r.stderr, r.stderr
    assert not out.exists() and not out.parent.exists(), "bad input must leave no output folder"


# ----------------------------------------------------------------------------------------------
GRID = ["--range", "5:7:2", "--offset", "-0.5:0.5:3", "--height", "0"]


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    base = tmp_path_factory.mktemp("map")
    a, b = base / "jobs1", base / "jobs2"
    ra = nc("shoot", "map", DRAG_FREE_SHOT, *GRID, "--jobs", 1, "--no-plots", "--out", a)
    rb = nc("shoot", "map", DRAG_FREE_SHOT, *GRID, "--jobs", 2, "--out", b)
    return ra, rb, a, b


def test_map_good_files_and_columns(small_map, free_flight_drag_free):
    free_flight = free_flight_drag_free
    ra, rb, a, b = small_map
    assert ra.returncode == 0 and rb.returncode == 0, (ra.stderr, rb.stderr)
    for f in ("config.resolved.yaml", "map.csv", "ranges.csv", "map.json", "timing.json"):
        assert (a / f).is_file(), f
    head, rows = read_rows(a / "map.csv")
    assert head == MAP_COLS and len(rows) == 2 * 3
    rhead, ranges = read_rows(a / "ranges.csv")
    assert rhead == RANGE_COLS and [float(x["range_m"]) for x in ranges] == [5.0, 7.0]
    for row in rows:
        assert row["outcome"] in ("captured", "grazed", "missed") and row["contact_held"] in ("yes", "no")
        assert row["status"] == "complete"
        # The contact depth: none without contact; a thread through the target only where it touched.
        assert float(row["max_penetration_m"]) >= 0 and int(row["pierced_queries"]) >= 0
        if row["first_contact_s"] == "":
            assert float(row["max_penetration_m"]) == 0 and int(row["pierced_queries"]) == 0, row
    # The warning says how many points' shots had a thread through the target, exactly when some did.
    pierced = sum(int(r["pierced_queries"]) > 0 for r in rows)
    assert (f"{pierced} of {len(rows)} points' shots had a thread" in ra.stderr) == (pierced > 0), ra.stderr
    for rg in ranges:
        R = float(rg["range_m"])
        t, c = centre_at(free_flight, R)
        assert float(rg["t_arrival_s"]) == pytest.approx(t, abs=1e-12)
        assert np.allclose([float(rg["aim_x_m"]), float(rg["aim_y_m"]), float(rg["aim_z_m"])], c, atol=1e-9)
        assert float(rg["aim_drop_m"]) == pytest.approx(-c[2], abs=1e-9)  # level gun: z_S is up
        pts = [r for r in rows if float(r["range_m"]) == R]
        # A hovering target sits at the aim point + offset (y_S = +y for a gun along +x) + height (z_S = +z).
        for p in pts:
            want = c + np.array([0, float(p["offset_m"]), float(p["height_m"])])
            assert np.allclose([float(p["x_m"]), float(p["y_m"]), float(p["z_m"])], want, atol=1e-9)
            assert np.allclose([float(p["x0_m"]), float(p["y0_m"]), float(p["z0_m"])], want, atol=1e-9)
        n = {k: sum(p["outcome"] == k for p in pts) for k in ("captured", "grazed", "missed")}
        assert [int(rg[k]) for k in ("captured", "grazed", "missed")] == [n["captured"], n["grazed"], n["missed"]]
        # The captured radius from the table: the farthest captured point nearer than every uncaught one.
        d = [(math.hypot(float(p["offset_m"]), float(p["height_m"])), p["outcome"] == "captured") for p in pts]
        uncaught = min([x for x, ok in d if not ok], default=math.inf)
        radius = max([x for x, ok in d if ok and x < uncaught], default=0.0)
        assert float(rg["captured_radius_m"]) == pytest.approx(radius, abs=1e-12)
    assert "captured radius" in ra.stdout and "one free shot" in ra.stdout and "load" in ra.stdout


def test_map_good_jobs_do_not_change_the_tables(small_map):
    _, _, a, b = small_map
    for f in ("map.csv", "ranges.csv", "map.json", "config.resolved.yaml"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f"{f} differs between --jobs 1 and --jobs 2"


def test_map_good_pictures(small_map):
    _, rb, _, b = small_map
    pytest.importorskip("matplotlib")
    for R in ("5", "7"):
        png = b / f"map_{R}m.png"
        assert png.is_file() and png.read_bytes()[:4] == b"\x89PNG", rb.stdout


def test_map_good_centre_point_is_the_aimed_shot(small_map, tmp_path):
    """The map's point at offset 0, height 0 is the shot `netcatch shoot --aim R` runs: same verdict."""
    _, rows = read_rows(small_map[2] / "map.csv")
    rows = [p for p in rows if (p["range_m"], p["offset_m"], p["height_m"]) == ("7", "0", "0")]
    assert len(rows) == 1
    out = tmp_path / "aim7"
    r = nc("shoot", DRAG_FREE_SHOT, "--aim", 7, "--no-plots", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    v = json.loads((out / "verdict.json").read_text())
    assert rows[0]["outcome"] == v["outcome"]
    assert float(rows[0]["first_contact_s"]) == v["first_contact_time"]
    assert float(rows[0]["enclosure_depth_m"]) == v["enclosure_depth"]


def test_map_good_twins(tmp_path):
    args = ["shoot", "map", DRAG_FREE_SHOT, "--range", 6, "--offset", "0:0.6:2", "--perturb", 2, "--jitter", 0.02, "--no-plots",
            "--jobs", 2, "--quiet", "--set", "duration=0.6"]
    a, b = tmp_path / "a", tmp_path / "b"
    assert nc(*args, "--out", a).returncode == 0
    assert nc(*args, "--out", b).returncode == 0
    assert (a / "map.csv").read_bytes() == (b / "map.csv").read_bytes(), "same seed, same twins"
    _, rows = read_rows(a / "map.csv")
    for p in rows:
        k, n = int(p["twins_captured"]), int(p["twins"])
        assert n == 2 and 0 <= k <= n
        own = 1 if p["outcome"] == "captured" else 0
        assert float(p["capture_probability"]) == pytest.approx((k + own) / (n + 1))
        assert (p["flips"] == "yes") == (k != own * n)
    assert json.loads((a / "map.json").read_text())["grid"]["perturb"] == 2


# ----------------------------------------------------------------------------------------------
# Suspicious but legal input (issue 14, D6): one warning line each on stderr, the run goes on (exit 0).
def warnings_of(r):
    return [line for line in r.stderr.splitlines() if ": warning: " in line]


def test_warnings_corner_masses_slower_than_the_knots(tmp_path):
    r = nc("net", "--set", "launch.speed=25", "--set", "duration=0.05", "--out", tmp_path / "a", "--quiet")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1, r.stderr
    assert "launch.corner_speed" in w[0] and "launch.speed" in w[0] and "slower" in w[0], w
    # Both set, corners faster: no warning; the default: none either.
    r = nc("net", "--set", "launch.speed=25", "--set", "launch.corner_speed=27.5", "--set", "duration=0.05",
           "--out", tmp_path / "b", "--quiet")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr
    r = nc("net", "--set", "duration=0.05", "--out", tmp_path / "c", "--quiet")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr
    # packed fires only the corner masses (launch.speed unused): nothing to warn about.
    r = nc("net", "--set", "launch.model=packed", "--set", "launch.speed=25", "--set", "duration=0.05",
           "--out", tmp_path / "d", "--quiet")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr


def test_warnings_split_damping_outside_symplectic_euler(tmp_path):
    # solver.damping = split (damped.yaml's and air_250g.yaml's) is a stage of symplectic Euler; RK4,
    # CVODE and Bullet integrate the force law: one warning naming the keys. Symplectic Euler: none.
    base = ("--set", "solver.damping=split", "--set", "duration=0.01", "--quiet")
    r = nc("net", *base, "--set", "solver.explicit_scheme=rk4", "--out", tmp_path / "rk4")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1, r.stderr
    assert "solver.damping = split" in w[0] and "solver.explicit_scheme = rk4" in w[0], w
    r = nc("net", *base, "--set", "solver.method=bdf-klu", "--out", tmp_path / "bdf")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1 and "solver.method = bdf-klu" in w[0], r.stderr
    r = nc("net", *base, "--out", tmp_path / "se")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr


def test_warnings_target_out_of_reach(tmp_path):
    # 30 m ahead, hovering: the net's centre gets ~20 m in 1 s.
    r = nc("shoot", "--set", "target.position=[30, 0, 0]", "--no-plots", "--out", tmp_path / "far", "--quiet")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1 and "target.position" in w[0] and "reach" in w[0], r.stderr
    assert json.loads((tmp_path / "far" / "verdict.json").read_text())["outcome"] == "missed"
    # The same place, but the target flies towards the gun at 25 m/s: they meet at ~0.67 s, no warning.
    r = nc("shoot", "--set", "target.position=[30, 0, -1.5]", "--set", "target.velocity=[-25, 0, 0]",
           "--set", "duration=0.8", "--no-plots", "--out", tmp_path / "coming", "--quiet")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr
    # Behind the muzzle.
    r = nc("shoot", "--set", "target.position=[-3, 0, 0]", "--set", "duration=0.2", "--no-plots",
           "--out", tmp_path / "behind", "--quiet")
    assert r.returncode == 0 and len(warnings_of(r)) == 1, r.stderr


def test_warnings_a_pierced_map_point_is_counted_and_named(tmp_path):
    # The map's pierce plumbing with a count that is not zero: at the former contact frequency 5000
    # rad/s the centred 8 m shot's threads reach the target's surface (the depth then equals the
    # skin R: the penalty pushes no harder, net/contact.h "Limits"); at the default it does not.
    point = ("--range", "8", "--offset", "0", "--height", "0", "--no-plots", "--quiet")
    # (5000 rad/s with the law of its time: the stiffened skin, the default since 2026-12-25, off)
    r = nc("shoot", "map", *point, "--set", "contact.frequency=5000", "--set", "contact.stiffness_mass=0",
           "--out", tmp_path / "soft")
    assert r.returncode == 0, r.stderr
    _, rows = read_rows(tmp_path / "soft" / "map.csv")
    assert len(rows) == 1 and int(rows[0]["pierced_queries"]) > 0, rows
    skin = 0.0005 + 0.005  # net.thread_radius + contact.thickness of shoot_default.yaml, m: a pierce is d >= R
    assert float(rows[0]["max_penetration_m"]) >= skin - 1e-9, rows
    w = warnings_of(r)
    assert len(w) == 1 and "1 of 1 points' shots had a thread" in w[0] and "now 5000 rad/s" in w[0], r.stderr
    assert "at the default 20000 rad/s" in w[0], w  # ContactParams' default, printed (not a literal)
    r = nc("shoot", "map", *point, "--out", tmp_path / "stiff")
    _, rows = read_rows(tmp_path / "stiff" / "map.csv")
    assert r.returncode == 0 and int(rows[0]["pierced_queries"]) == 0 and warnings_of(r) == [], r.stderr


def test_warnings_static_fire_test_differs_from_the_headline(tmp_path):
    """Issue 14, D6: paper_field arms auto-fire with fire.test = static, the paper's test, while the
    README's headline capture rate uses time_of_flight: one warning naming fire.test, in `run` and
    once per `batch` (not once per trial); none with time_of_flight or when nothing is ever armed."""
    short = ("--set", "duration=0.2", "--no-plots", "--quiet")
    r = nc("run", "paper_field", *short, "--out", tmp_path / "static")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1, r.stderr
    assert w[0].startswith("netcatch run: warning: fire.test = static") and "time_of_flight" in w[0], w
    r = nc("batch", "paper_field", "--trials", "3", "--jobs", "1", "--set", "duration=0.2", "--quiet",
           "--out", tmp_path / "batch")
    w = warnings_of(r)
    assert r.returncode == 0 and len(w) == 1 and w[0].startswith("netcatch batch: warning: fire.test"), r.stderr
    r = nc("run", "paper_field", *short, "--set", "fire.test=time_of_flight", "--out", tmp_path / "tof")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr
    # Static, but no pursuer is ever commanded into capture: nothing fires, nothing to warn about.
    r = nc("run", "paper_field", *short, "--set", 'modes.commands=["0 takeoff", "5 search"]', "--out",
           tmp_path / "unarmed")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr
    # pursuit_default already fires on time_of_flight.
    r = nc("run", *short, "--out", tmp_path / "default")
    assert r.returncode == 0 and warnings_of(r) == [], r.stderr


# ----------------------------------------------------------------------------------------------
# cli.replay
TRUTH_WORDS = {0: "missed", 1: "grazed", 2: "captured"}  # README, "draws.csv"


@pytest.fixture(scope="module")
def validation(tmp_path_factory):
    # The boundary draw puts most targets near the capture rim: seed 7's three are grazed, grazed and
    # captured, each agreeing with its perturbed twin (a contact shot costs ~40 free shots: a few draws
    # only). Seed 6 (captured, grazed, captured at contact.frequency 5000) captures all three at the
    # default 20000.
    out = tmp_path_factory.mktemp("replay") / "val"
    r = nc("envelope", "validate", "--set", "validation.draws=3", "--set", "validation.distribution=boundary",
           "--set", "seed=7", "--set", "validation.bootstrap=0", "--quiet", "--no-plots", "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "summary.json").is_file() and not (out / "envelope.png").exists(), "--no-plots: no picture"
    return out


def test_replay_reruns_every_draw_to_its_recorded_verdict(validation, tmp_path):
    _, rows = read_rows(validation / "draws.csv")
    assert len(rows) == 3 and [int(float(r["draw"])) for r in rows] == list(range(3))
    assert {r["truth"] for r in rows} == {"1", "2"}, "a graze and a capture to replay"
    assert len({r["yaw"] for r in rows}) == 3, "every draw records its own heading"
    for r in rows:
        k = int(float(r["draw"]))
        out = tmp_path / f"d{k}"
        p = nc("envelope", "replay", validation, "--draw", k, "--no-plots", "--out", out)
        assert p.returncode == 0 and "agrees with draws.csv" in p.stdout, p.stdout + p.stderr
        v = json.loads((out / "verdict.json").read_text())
        assert v["outcome"] == TRUTH_WORDS[int(float(r["truth"]))], (k, v["outcome"], r["truth"])
        assert v["first_contact_time"] == float(r["first_contact_time"]), (k, v, r["first_contact_time"])


def test_replay_finds_a_loop_state_in_its_run_folder(tmp_path):
    # A --from-runs validation: the draw's target path comes from the run's decision log.
    runs = tmp_path / "runs"
    r = nc("batch", "paper_sim", "--trials", "1", "--quiet", "--out", runs, "--set", "duration=5", "--set",
           'modes.commands=["0 search", "1 surround", "3 capture"]', "--set", "scorer.kind=envelope", "--set",
           "output.decision_states=true", "--set", "fire.table=envelope/loop.json")
    assert r.returncode == 0, r.stderr
    val = tmp_path / "val"
    r = nc("envelope", "validate", "--from-runs", runs, "--set", "validation.draws=2", "--set",
           "validation.bootstrap=0", "--set", "validation.table=envelope/loop.json",
           "--set", "validation.min_coverage=0", "--quiet", "--no-plots", "--out", val)  # (a short trial's early states)
    assert r.returncode == 0, r.stderr
    _, rows = read_rows(val / "draws.csv")
    assert len(rows) == 2 and all(r["source"] == "0" for r in rows), rows
    for k in (0, 1):
        p = nc("envelope", "replay", val, "--draw", k)
        assert p.returncode == 0 and "a logged loop state" in p.stdout and "agrees with draws.csv" in p.stdout, \
            p.stdout + p.stderr
    # Without the run folder the state cannot be found: exit 2 naming validation.from_runs.
    (runs / "decisions.csv").unlink()
    p = nc("envelope", "replay", val, "--draw", "0")
    assert p.returncode == 2 and "decisions.csv" in p.stderr, p.stderr


def test_replay_bad_input_exits_2_naming_it(validation, tmp_path):
    out = tmp_path / "o"
    for draw in ("3", "-1"):
        p = nc("envelope", "replay", validation, "--draw", draw, "--out", out)
        assert p.returncode == 2 and "--draw" in p.stderr and "0 to 2" in p.stderr, p.stderr
        assert not out.exists()
    p = nc("envelope", "replay", tmp_path, "--draw", "0", "--out", out)
    assert p.returncode == 2 and "FOLDER" in p.stderr and "config.resolved.yaml" in p.stderr, p.stderr
    assert not out.exists()
    # The table changed since (its hash in summary.json no longer matches).
    other = tmp_path / "other"
    other.mkdir()
    for f in ("config.resolved.yaml", "draws.csv"):
        (other / f).write_bytes((validation / f).read_bytes())
    s = json.loads((validation / "summary.json").read_text())
    s["table_hash"] = "0123456789abcdef"
    (other / "summary.json").write_text(json.dumps(s))
    p = nc("envelope", "replay", other, "--draw", "0", "--out", out)
    assert p.returncode == 2 and "validation.table" in p.stderr and "0123456789abcdef" in p.stderr, p.stderr
    assert not out.exists()
    # A table_hash that is not a string (was exit 1, an internal error; found by fuzz_cli.py).
    s["table_hash"] = 12
    (other / "summary.json").write_text(json.dumps(s))
    p = nc("envelope", "replay", other, "--draw", "0", "--out", out)
    assert p.returncode == 2 and "table_hash" in p.stderr and "a string" in p.stderr, p.stderr
    assert not out.exists()
    # A draws.csv row that validate cannot have written is refused naming the column (these were
    # flown: a NaN target, an outcome code of 1e300, a launch far outside the table's grid).
    (other / "summary.json").write_bytes((validation / "summary.json").read_bytes())
    head, _ = read_rows(validation / "draws.csv")
    lines = (validation / "draws.csv").read_text().splitlines()
    for col, value, expected in [("truth", "7", "an outcome code"), ("x_S", "nan", "a finite number"),
                                 ("yaw", "inf", "a finite number"), ("twin_truth", "1e300", "an outcome code"),
                                 ("first_contact_time", "-2", "-1 without contact"),
                                 ("shooter_vx", "1e300", "inside the table's grid")]:
        cells = lines[1].split(",")
        cells[head.index(col)] = value
        (other / "draws.csv").write_text("\n".join([lines[0], ",".join(cells), *lines[2:]]) + "\n")
        p = nc("envelope", "replay", other, "--draw", "0", "--out", out)
        assert p.returncode == 2 and "draws.csv: row 0" in p.stderr and expected in p.stderr, (col, p.stderr)
        assert col in p.stderr or col == "shooter_vx", (col, p.stderr)
        assert not out.exists()
