"""Opening metrics written by `netcatch net` and `netcatch shoot` (issue 9; label `regression`).

Run by ctest (test/cli/CMakeLists.txt) as cli.opening: the functions test_opening_*.
    opening.csv     one row per output sample, the header naming each column with its unit;
                    its mouth area recomputed here from nodes.npz with numpy (edge polygon projected
                    on the plane normal to the centre of mass's velocity), so a metric taken on
                    another plane, or of other knots, fails
    plot            apps/plot_opening.py draws a run headless
    launch.model    an unknown model exits 2 naming the key, nothing written; accordion and packed run
    stats.json      the "opening" summary (new keys; the existing keys are still there), finite;
                    the drag-free net (net_drag_free.yaml, the default until 2026-12-25) opens fully
                    between 0.15 and 0.30 s (measured: 90 % of nominal at 0.21 s, 4.2 m) and is
                    closing again by 6 m
    default net     the physical default of D2 (data/scenarios/net_default.yaml: air, 250 g, nylon
                    damping, spread 20) keeps >= 60 % of the mouth over 4-8 m along the axis (the
                    issue's goal; measured 0.613), and its shot at a hovering Mavic 8 m out
                    (shoot_default.yaml, the default contact) is captured with no thread reaching
                    the target's surface

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_opening_cli.py -q
"""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from cli_common import netcatch_bin

REPO = Path(__file__).resolve().parents[2]
NS = 19
OPENING_COLS = ["t_s", "mouth_area_m2", "mouth_fraction", "distance_m", "axial_distance_m", "speed_m_per_s",
                "corner_diagonal_m", "corner_area_m2", "pocket_area_m2", "max_depth_m", "dir_x", "dir_y", "dir_z"]
SUMMARY_KEYS = ["nominal_area_m2", "pocket_depth_m", "max_mouth_fraction", "max_mouth_area_m2", "t_at_max_s",
                "distance_at_max_m", "axial_distance_at_max_m", "max_corner_diagonal_m", "max_pocket_area_m2",
                "t_at_max_pocket_s", "mouth_fraction_at_axial_distance", "window_4_8m_min_fraction",
                "open_60pct_from_m", "open_60pct_to_m"]
OLD_NET_KEYS = ["status", "solver", "wall_seconds", "seed", "num_nodes", "num_threads", "total_mass_kg", "outputs"]


def run(cmd, *args, timeout=300):
    return subprocess.run([netcatch_bin(), cmd, *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


@pytest.fixture(scope="module")
def net_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("opening") / "net"
    # The drag-free shot (explicit solver, 1 kHz output), 0.5 s: past the maximum and past 8 m. Its
    # centre flies at the launch speed (no drag), which the summary's figures below rest on.
    r = run("net", REPO / "data" / "scenarios" / "net_drag_free.yaml", "--set", "duration=0.5", "--out", out,
            "--quiet")
    assert r.returncode == 0, r.stderr
    return out


def test_opening_csv_columns_and_rows(net_run):
    header, rows = read_csv(net_run / "opening.csv")
    assert header == OPENING_COLS
    s = json.loads((net_run / "stats.json").read_text())
    assert len(rows) == s["outputs"] == 501
    for k, row in enumerate(rows):
        assert len(row) == len(OPENING_COLS) and all(math.isfinite(x) for x in row), (k, row)
        assert row[0] == pytest.approx(k / 1000.0, abs=1e-12)
    # Folded at launch: the knot grid scaled by fold_scale 0.1 in the muzzle plane, normal to the
    # flight: 1 % of the nominal area (a plane containing the axis would see ~0).
    assert rows[0][2] == pytest.approx(0.01, rel=1e-3)
    assert rows[0][3] == 0.0 and rows[0][4] == 0.0


def test_opening_csv_matches_numpy_recomputation(net_run):
    np = pytest.importorskip("numpy")
    _, rows = read_csv(net_run / "opening.csv")
    rows = np.array(rows)
    with np.load(net_run / "nodes.npz") as z:
        t, pos, masses = z["t"], z["positions"], z["masses"]
    edge = ([(0, b) for b in range(NS - 1)] + [(a, NS - 1) for a in range(NS - 1)] +
            [(NS - 1, b) for b in range(NS - 1, 0, -1)] + [(a, 0) for a in range(NS - 1, 0, -1)])
    edge = np.array([a * NS + b for a, b in edge])
    com = (pos * masses[None, :, None]).sum(axis=1) / masses.sum()
    for k in (1, 120, 210, 300, 499):
        v = (com[k + 1] - com[k - 1]) / (t[k + 1] - t[k - 1])
        n = v / np.linalg.norm(v)
        p = pos[k, edge] - pos[k, edge].mean(axis=0)
        signed = 0.5 * np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0) @ n
        c = pos[k, NS * NS:NS * NS + 4]
        turn = np.sign(0.5 * np.cross(c[2] - c[0], c[3] - c[1]) @ n)  # the corners' sense (opening.h)
        area = max(0.0, turn * signed)
        assert rows[k, 1] == pytest.approx(area, rel=1e-9, abs=1e-12), k
        assert rows[k, 2] == pytest.approx(area / 4.0, rel=1e-9, abs=1e-12), k
        np.testing.assert_allclose(rows[k, 10:13], n, atol=1e-9)
        d = 0.5 * (np.linalg.norm(pos[k, NS * NS] - pos[k, NS * NS + 2]) +
                   np.linalg.norm(pos[k, NS * NS + 1] - pos[k, NS * NS + 3]))
        assert rows[k, 6] == pytest.approx(d, rel=1e-9), k
        assert rows[k, 4] == pytest.approx(com[k, 0] - com[0, 0], rel=1e-9), k


def test_opening_stats_summary_of_the_drag_free_shot(net_run):
    s = json.loads((net_run / "stats.json").read_text())
    for k in OLD_NET_KEYS:
        assert k in s, f"existing key {k} missing from stats.json"
    o = s["opening"]
    assert sorted(o) == sorted(SUMMARY_KEYS)
    for k in SUMMARY_KEYS:
        if k != "mouth_fraction_at_axial_distance":
            assert isinstance(o[k], (int, float)) and math.isfinite(o[k]), (k, o[k])
    at = o["mouth_fraction_at_axial_distance"]
    assert sorted(at) == ["4m", "5m", "6m", "8m"] and all(math.isfinite(at[k]) for k in at), at
    assert o["nominal_area_m2"] == pytest.approx(4.0, rel=1e-12)
    # Measured by an earlier session: 90 % of nominal at 0.21 s (4.2 m), 64 % at 5 m, 32 % at 6 m,
    # 3 % at 8 m.
    assert 0.15 <= o["t_at_max_s"] <= 0.30, o
    assert 0.85 <= o["max_mouth_fraction"] <= 1.05, o
    assert o["axial_distance_at_max_m"] == pytest.approx(20.0 * o["t_at_max_s"], rel=0.03), o
    assert at["4m"] > 0.8 and at["6m"] < 0.5 and at["8m"] < 0.2, at
    _, rows = read_csv(net_run / "opening.csv")
    assert o["max_mouth_fraction"] == max(r[2] for r in rows)


def test_opening_written_by_shoot(tmp_path):
    out = tmp_path / "shot"
    r = run("shoot", "--set", "capture.stop_at_verdict=true", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    header, rows = read_csv(out / "opening.csv")
    assert header == OPENING_COLS
    s = json.loads((out / "stats.json").read_text())
    for k in OLD_NET_KEYS + ["verdict", "contact"]:
        assert k in s, f"existing key {k} missing from stats.json"
    assert len(rows) == s["outputs"] and len(rows) > 10
    assert all(math.isfinite(x) for row in rows for x in row)
    o = s["opening"]
    assert sorted(o) == sorted(SUMMARY_KEYS)
    assert 0.15 <= o["t_at_max_s"] <= 0.30, o


def test_opening_plot_script(net_run, tmp_path):
    """apps/plot_opening.py draws the run headless (PNG written); a folder without opening.csv: exit 2."""
    pytest.importorskip("matplotlib")
    png = tmp_path / "opening.png"
    r = subprocess.run([sys.executable, str(REPO / "apps" / "plot_opening.py"), str(net_run), "--png", str(png)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "Warning" not in r.stderr, r.stderr
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = subprocess.run([sys.executable, str(REPO / "apps" / "plot_opening.py"), str(tmp_path / "none")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "opening.csv" in r.stderr


def test_opening_bad_launch_model(tmp_path):
    """An unknown launch.model: exit 2 naming the key, the value and the models; nothing written."""
    out = tmp_path / "bad"
    for cmd in ("net", "shoot"):
        r = run(cmd, "--set", "launch.model=canister", "--out", out, "--quiet")
        assert r.returncode == 2, (cmd, r.stderr)
        assert "launch.model" in r.stderr and "canister" in r.stderr, r.stderr
        assert "accordion" in r.stderr and "packed" in r.stderr, r.stderr
        assert not out.exists(), f"{cmd}: a bad launch.model wrote {out}"


def test_opening_accordion_launch(tmp_path):
    """launch.model=accordion runs from both commands and opens earlier than the folded launch (its
    knots leave with a share of the corners' sideways speed: net_model.h); packed (knots at rest,
    paid out by the corner masses) flies slower than folded at the same corner speed. On the drag-free
    net (net_drag_free.yaml, the default until 2026-12-25), where those orders were measured: with the
    default net (air, 250 g weights) accordion and folded peak together (0.264 / 0.263 s, 2026-12-25)."""
    figures = {}
    for model in ("folded", "accordion", "packed"):
        out = tmp_path / model
        r = run("net", REPO / "data" / "scenarios" / "net_drag_free.yaml", "--set", "duration=0.3", "--set", f"launch.model={model}", "--set", "output.nodes=false",
                "--out", out, "--quiet")
        assert r.returncode == 0, r.stderr
        figures[model] = json.loads((out / "stats.json").read_text())["opening"]
        assert f"model: {model}" in (out / "config.resolved.yaml").read_text()
    assert figures["accordion"]["t_at_max_s"] < figures["folded"]["t_at_max_s"], figures
    # packed: the maximum comes later (the corner masses share their momentum with the net).
    assert figures["packed"]["t_at_max_s"] > figures["folded"]["t_at_max_s"], figures
    r = run("shoot", REPO / "data" / "scenarios" / "shoot_drag_free.yaml", "--set", "launch.model=accordion",
            "--set", "capture.stop_at_verdict=true",
            "--out", tmp_path / "shot", "--quiet")
    assert r.returncode == 0, r.stderr


def test_opening_default_net_keeps_the_mouth_open_and_captures(tmp_path):
    out = tmp_path / "net"
    r = run("net", "--set", "output.nodes=false", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    o = json.loads((out / "stats.json").read_text())["opening"]
    # The goal: >= 60 % over the pursuers' 4-8 m; the drag-free net keeps it to 5.0 m only.
    assert o["window_4_8m_min_fraction"] >= 0.60, o
    assert o["open_60pct_from_m"] <= 4.0 and o["open_60pct_to_m"] >= 8.0, o
    shot = tmp_path / "shot"
    r = run("shoot", "--no-plots", "--out", shot, "--quiet")
    assert r.returncode == 0, r.stderr
    s = json.loads((shot / "stats.json").read_text())
    assert s["verdict"]["outcome"] == "captured" and s["verdict"]["contact_held"], s["verdict"]
    assert s["contact"]["pierced_queries"] == 0 and "reached the target's surface" not in r.stderr, s["contact"]
