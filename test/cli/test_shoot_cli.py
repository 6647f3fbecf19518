"""Regression tests of `netcatch shoot` (the net shot at a target, label `regression`).

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions test_<group>_*:
    cli.shoot_bad    bad input: exit 2, a message naming the key, no output folder
    cli.shoot_good   the default shot: its files and their columns; a centred hit is captured;
                     same config twice => byte-identical outputs except the wall-time fields of
                     stats.json; the resolved config reproduces the run; the shot ends at its
                     verdict unless --full-window, which gives the same verdict; shot.png drawn
                     (not with --no-plots); the pierce warning (a thread reaching the target's
                     surface, contact.h "Limits") is printed exactly when stats.json counts a pierce:
                     not on the default shot (contact.frequency 20000), on the same shot at 5000

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_shoot_cli.py -q
"""

import csv
import json
import subprocess
from pathlib import Path

import pytest

from cli_common import netcatch_bin

FILES = ("config.resolved.yaml", "corners.csv", "nodes.npz", "stats.json", "target.csv", "contacts.csv",
         "verdict.json")
TARGET_COLS = ["t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"]
CONTACT_COLS = ["t", "num_contacts", "max_penetration", "fx", "fy", "fz", "tx", "ty", "tz"]
HIT_POSITION = [8.0, 0.02, -0.79]  # shoot_default.yaml's target: on the net centre's path at 8 m


def shoot(*args, timeout=300):
    return subprocess.run([netcatch_bin(), "shoot", *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def stats_without_wall_time(path):
    s = json.loads(Path(path).read_text())
    s.pop("wall_seconds")
    s["contact"].pop("seconds")
    return s


# ----------------------------------------------------------------------------------------------
BAD = [
    ("unknown_key", ["target.positon=[1, 2, 3]"], "target.positon"),
    ("bad_motion", ["target.motion=teleport"], "target.motion"),
    ("negative_stiffness", ["contact.frequency=-5"], "contact.frequency"),
    ("missing_mesh", ["target.mesh=meshes/no_such.obj"], "target.mesh"),
    ("bullet_cannot_take_a_target", ["solver.method=bullet"], "solver.method"),
    ("bad_capture", ["capture.judge_delay=0"], "capture.judge_delay"),
    # Issue 11: the narrow phase and the distance field's resolution.
    ("unknown_narrow_phase", ["contact.narrow_phase=bvh"], "contact.narrow_phase"),
    ("sdf_cell_too_coarse", ["contact.narrow_phase=sdf", "contact.sdf_cell=0.01"], "contact.sdf_cell"),
    ("sdf_cell_too_fine", ["contact.narrow_phase=sdf", "contact.sdf_cell=1e-5"], "contact.sdf_cell"),
    # Issue 11 D3: the stiffened skin (contact.h): its mass, and a start that is not inside the skin.
    ("negative_stiffness_mass", ["contact.stiffness_mass=-0.001"], "contact.stiffness_mass"),
    ("stiffness_mass_too_large", ["contact.stiffness_mass=0.5"], "contact.stiffness_mass"),
    ("stiff_depth_beyond_the_skin", ["contact.stiffness_mass=0.008", "contact.stiff_depth=0.006"], "contact.stiff_depth"),
]


@pytest.mark.parametrize("case_id,overrides,must", BAD, ids=[b[0] for b in BAD])
def test_shoot_bad_input(tmp_path, case_id, overrides, must):
    out = tmp_path / "out" / "shot"
    args = []
    for o in overrides:
        args += ["--set", o]
    r = shoot(*args, "--out", out)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert must in r.stderr, r.stderr
    assert not out.exists() and not out.parent.exists(), "bad input must leave no output folder"


# Issue 11: a target mesh that bounds no volume: exit 2 naming target.mesh and the file.
BAD_MESHES = {
    # one triangle: open
    "open": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    # a closed tetrahedron wound inside out (negative volume)
    "inside_out": "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 4 2\nf 2 4 3\nf 1 3 4\n",
    # two closed tetrahedra, the second inside out: positive total volume, one shell of negative volume
    "one_shell_inside_out": "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0\nv 0 0 0.2\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n"
                            "v 1 0 0\nv 1.1 0 0\nv 1 0.1 0\nv 1 0 0.1\nf 5 6 7\nf 5 8 6\nf 6 8 7\nf 5 7 8\n",
}


@pytest.mark.parametrize("kind", sorted(BAD_MESHES))
def test_shoot_bad_mesh(tmp_path, kind):
    mesh = tmp_path / f"{kind}.obj"
    mesh.write_text(BAD_MESHES[kind])
    out = tmp_path / "out" / "shot"
    for narrow_phase in ("fcl", "sdf"):
        r = shoot("--set", f"target.mesh={mesh}", "--set", f"contact.narrow_phase={narrow_phase}", "--out", out)
        assert r.returncode == 2, (kind, narrow_phase, r.returncode, r.stdout, r.stderr)
        assert "target.mesh" in r.stderr and str(mesh) in r.stderr, r.stderr
        assert not out.exists() and not out.parent.exists(), "bad input must leave no output folder"


# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def default_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("shoot")
    a, b = base / "a", base / "b"
    return shoot("--out", a), shoot("--out", b, "--quiet", "--no-plots"), a, b


def test_shoot_good_default_files(default_runs):
    ra, rb, a, _ = default_runs
    assert ra.returncode == 0 and rb.returncode == 0, (ra.stderr, rb.stderr)
    for f in FILES:
        assert (a / f).is_file(), f
    v = json.loads((a / "verdict.json").read_text())
    assert v["outcome"] in ("captured", "grazed", "missed")
    assert json.loads((a / "stats.json").read_text())["verdict"] == v
    head, rows = read_csv(a / "target.csv")
    # The shot ends at its verdict (capture.stop_at_verdict, the default): at the first output time at
    # or after first contact + judge_delay (0.15 s), at 200 Hz, t = 0 included; the verdict is taken
    # at the output time before it (capture.h).
    t_j = v["first_contact_time"] + 0.15
    assert v["first_contact_time"] > 0.3 and t_j - 0.005 < v["window_end"] <= t_j + 1e-12
    assert t_j - 1e-12 <= rows[-1][0] < t_j + 0.005
    assert head == TARGET_COLS and len(rows) == round(rows[-1][0] * 200) + 1
    assert rows[0][1:4] == HIT_POSITION  # shoot_default.yaml's target, kinematic and hovering
    head, crows = read_csv(a / "contacts.csv")
    assert head == CONTACT_COLS and len(crows) == len(rows)
    assert "--full-window" in ra.stdout  # the summary says how to get the whole window
    # The default target hovers where the net's bunched centre passes (shoot_test): captured, in contact.
    assert v["outcome"] == "captured" and any(r[1] > 0 for r in crows)


def test_shoot_good_same_config_identical(default_runs):
    _, _, a, b = default_runs
    for f in FILES:
        if f == "stats.json":
            assert stats_without_wall_time(a / f) == stats_without_wall_time(b / f)
        else:
            assert (a / f).read_bytes() == (b / f).read_bytes(), f"{f} differs between two identical runs"


def test_shoot_good_reproducible_from_resolved_config(default_runs, tmp_path):
    _, _, a, _ = default_runs
    again = tmp_path / "again"
    r = shoot(a / "config.resolved.yaml", "--out", again, "--quiet")
    assert r.returncode == 0, r.stderr
    for f in ("corners.csv", "target.csv", "contacts.csv", "verdict.json", "config.resolved.yaml"):
        assert (again / f).read_bytes() == (a / f).read_bytes(), f


def test_shoot_good_centred_hit_captured(default_runs):
    # HIT_POSITION is shoot_default.yaml's own target (the net centre's path at 8 m), so the default run
    # is the centred hit: its shot is shared (a contact shot at the default 20000 rad/s costs ~3x a 5000
    # one).
    ra, _, out, _ = default_runs
    assert read_csv(out / "target.csv")[1][0][1:4] == HIT_POSITION
    v = json.loads((out / "verdict.json").read_text())
    assert v["outcome"] == "captured" and v["contact_held"], v
    assert "captured" in ra.stdout
    _, rows = read_csv(out / "contacts.csv")
    assert rows[-1][0] < 0.6, "capture.stop_at_verdict ends the shot at the verdict"
    first = next(r for r in rows if r[1] > 0)
    assert first[0] >= v["first_contact_time"] - 1e-12 and first[3] > 0  # pushed along +x


def test_shoot_good_pierce_warning(default_runs, tmp_path):
    # The warning is printed exactly when stats.json counts a pierce: at the default contact (20000
    # rad/s) the default capture stays inside the skin (no pierce, no warning); at 5000 rad/s (the
    # default until 2026-12-24) the weights' pull pushes the threads to the Mavic's surface (issue 9:
    # README "What it does to captures") and the warning says so. That the default contact does not
    # pierce centred captures beyond this one shot (its 1e-9 twins, both nets, 5 and 8 m: the verdict
    # near the rim is chaotic) is ShootValidation.StiffContactDoesNotPierceCentredCaptures' to guard;
    # this test guards the CLI's report of it (two twin shots here were the same physics again).
    ra, rb, a, b = default_runs
    skin = 0.0005 + 0.005  # net.thread_radius + contact.thickness of shoot_default.yaml, m
    for r, d in ((ra, a), (rb, b)):
        assert "reached the target's surface" not in r.stderr, r.stderr
        c = json.loads((d / "stats.json").read_text())["contact"]
        assert c["pierced_queries"] == 0 and 0 < c["max_penetration"] < skin, (d, c)
    soft = tmp_path / "soft"
    # (5000 rad/s with the law of its time: the stiffened skin, the default since 2026-12-25, off)
    r = shoot("--set", "contact.frequency=5000", "--set", "contact.stiffness_mass=0", "--out", soft, "--quiet",
              "--no-plots")
    assert r.returncode == 0, r.stderr
    c = json.loads((soft / "stats.json").read_text())["contact"]
    assert c["pierced_queries"] > 0 and c["max_penetration"] >= skin - 1e-9, c  # a pierce is d >= R
    assert "reached the target's surface" in r.stderr, r.stderr


def test_shoot_good_full_window_same_verdict(default_runs, tmp_path):
    """--full-window runs the whole duration (here 0.7 s, 141 outputs at 200 Hz) and its verdict is the
    one the default shot (duration 1 s), stopped at the verdict (window end ~0.54 s), gave: nothing after
    the judgement enters it. (0.7 s, not the default 1 s: 0.16 s of the held net past the verdict show
    it as well, and the contact after it is the shot's dearest part at the default 20000 rad/s.)"""
    _, _, a, _ = default_runs
    out = tmp_path / "full"
    r = shoot("--full-window", "--set", "duration=0.7", "--no-plots", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    _, rows = read_csv(out / "target.csv")
    assert len(rows) == 141 and rows[-1][0] == pytest.approx(0.7)
    assert json.loads((a / "verdict.json").read_text())["window_end"] < 0.7 - 0.1
    full = json.loads((out / "verdict.json").read_text())
    stopped = json.loads((a / "verdict.json").read_text())
    for k in ("outcome", "first_contact_time", "contact_held", "enclosure_depth", "contact_time", "window_end"):
        assert full[k] == stopped[k], (k, full[k], stopped[k])
    assert "stop_at_verdict: false" in (out / "config.resolved.yaml").read_text()
    # The stopped shot's trajectory is the first part of the full one, to the last digit.
    assert (out / "corners.csv").read_text().startswith((a / "corners.csv").read_text())


def test_shoot_good_picture(default_runs):
    """shot.png: a PNG drawn by apps/plot_net.py (the net at launch, before contact, at first contact
    and at the verdict, with the target); not drawn with --no-plots."""
    ra, _, a, b = default_runs
    pytest.importorskip("matplotlib")
    png = a / "shot.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", ra.stdout
    assert "shot.png" in ra.stdout
    assert not (b / "shot.png").exists()
