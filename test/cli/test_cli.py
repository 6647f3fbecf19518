"""Regression tests of the `netcatch` program (label `regression`).

Run by ctest (test/cli/CMakeLists.txt), one ctest per group of functions named test_<group>_*:
    cli.bad_config   the bad-input table: exit 2, a message naming the key path, no output folder
    cli.good_run     a short good shot: the 4 outputs, their formats, reproducibility
    cli.timeout      solver.timeout ends the run with status timeout, exit 3, partial trajectory kept
    cli.golden       corners.csv against the goldens in test/cli/golden/

By hand (from the repo root, after a build):
    NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli -q

Regenerating the goldens (after a deliberate change of the dynamics or of an integrator; review the
diff of test/cli/golden/ before committing it):
    NETCATCH_REGEN_GOLDEN=1 ctest --test-dir build -R cli.golden --output-on-failure
or  NETCATCH_REGEN_GOLDEN=1 NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli -k test_golden_
Each golden is the corners.csv of the `netcatch net` command listed with it in GOLDENS below.
"""

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DEFAULT_SCENARIO = REPO / "data" / "scenarios" / "net_default.yaml"
GOLDEN_DIR = HERE / "golden"

CORNER_HEADER = "t," + ",".join(f"c{c}_{a}" for c in range(4) for a in "xyz")
OUTPUT_FILES = ("config.resolved.yaml", "corners.csv", "nodes.npz", "stats.json")
SOLVER_STAT_KEYS = ("steps", "rhs_evals", "jac_evals", "lin_setups", "nonlin_iters",
                    "nonlin_conv_fails", "err_test_fails")
NS = 19
NUM_NODES = NS * NS + 4  # 365
NUM_THREADS = 2 * NS * (NS - 1) + 4  # 688


def run_net(*args, timeout=600):
    """Runs `netcatch net ARGS...`; returns the CompletedProcess (text mode, stdin closed)."""
    return subprocess.run([netcatch_bin(), "net", *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def sets(*pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


def read_corners(path):
    """corners.csv -> (header line, rows as lists of floats)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = ",".join(rows[0])
    return header, [[float(x) for x in r] for r in rows[1:]]


# ----------------------------------------------------------------------------------------------
# cli.bad_config: each entry is (id, YAML snippet or None, --set overrides or None, substrings the
# error message must contain). The YAML snippet is written to a file that includes the default
# scenario and adds the snippet on top; the --set form runs on the default scenario. Every case
# must exit 2, print the substrings to stderr, and leave no output folder (not even its parent).
BAD_CONFIGS = [
    ("unknown_top_level_key", "foo: 1\n", ["foo=1"], ["foo"]),
    ("unknown_nested_key", "net:\n  foo: 1\n", ["net.foo=1"], ["net.foo"]),
    ("int_not_a_number", 'net:\n  nodes_per_side: "abc"\n', ["net.nodes_per_side=abc"],
     ["net.nodes_per_side", "abc"]),
    ("int_not_an_integer", "net:\n  nodes_per_side: 2.5\n", ["net.nodes_per_side=2.5"],
     ["net.nodes_per_side", "2.5"]),
    ("vector_given_a_scalar", "launch:\n  direction: 5\n", ["launch.direction=5"], ["launch.direction"]),
    ("vector_of_two", "launch:\n  direction: [1, 0]\n", ["launch.direction=[1,0]"], ["launch.direction"]),
    ("tolerance_not_numeric", 'solver:\n  rtol: "tight"\n', ["solver.rtol=tight"], ["solver.rtol", "tight"]),
    ("negative_thread_radius", "net:\n  thread_radius: -0.001\n", ["net.thread_radius=-0.001"],
     ["net.thread_radius", "-0.001"]),
    ("one_node_per_side", "net:\n  nodes_per_side: 1\n", ["net.nodes_per_side=1"], ["net.nodes_per_side"]),
    ("zero_launch_direction", "launch:\n  direction: [0, 0, 0]\n", ["launch.direction=[0,0,0]"],
     ["launch.direction"]),
    ("bad_enum_method", "solver:\n  method: rk45\n", ["solver.method=rk45"], ["solver.method", "rk45"]),
    ("bad_enum_drag_model", "net:\n  drag_model: stokes\n", ["net.drag_model=stokes"],
     ["net.drag_model", "stokes"]),
    ("negative_duration", "duration: -1\n", ["duration=-1"], ["duration"]),
    ("nan_duration", "duration: .nan\n", ["duration=.nan"], ["duration"]),
    ("zero_output_rate", "output:\n  rate_hz: 0\n", ["output.rate_hz=0"], ["output.rate_hz"]),
    ("negative_timeout", "solver:\n  timeout: -1\n", ["solver.timeout=-1"], ["solver.timeout"]),
    ("section_given_a_value", "net: 5\n", ["net=5"], ["net"]),
    ("value_given_a_section", "net:\n  thread_radius:\n    x: 1\n", ["net.thread_radius.x=1"],
     ["net.thread_radius"]),
    # (the paper's drag form named: the default net flies with the air model, which Bullet has)
    ("bullet_with_paper_drag", "solver:\n  method: bullet\nnet:\n  drag_model: paper\n  drag_coefficient: 0.1\n",
     ["solver.method=bullet", "net.drag_model=paper", "net.drag_coefficient=0.1"], ["net.drag_model"]),
    # a quoted number is text, never silently a number (issue 13)
    ("quoted_number_duration", "duration: '1e3'\n", ["duration='1e3'"], ["duration", "quoted"]),
    ("quoted_number_nodes", 'net:\n  nodes_per_side: "1000"\n', ['net.nodes_per_side="1000"'],
     ["net.nodes_per_side", "quoted"]),
    ("quoted_vector_element", "launch:\n  direction: [1, '0', 0]\n",
     ["launch.direction=[1,'0',0]"], ["launch.direction", "quoted"]),
    # size guards: a mistyped size is refused before it runs out of memory (issue 13)
    ("huge_duration", "duration: 90\noutput:\n  rate_hz: 100000\n", ["duration=90", "output.rate_hz=100000"],
     ["duration", "GiB", "output.rate_hz"]),
    ("duration_beyond_a_net_flight", "duration: 1000\n", ["duration=1000"], ["duration", "must be <= 100.0 (s)"]),
    ("huge_net", "net:\n  nodes_per_side: 1000\n", ["net.nodes_per_side=1000"], ["net.nodes_per_side", "GiB"]),
    # --set only
    ("set_without_equals", None, ["net.thread_radius"], ["net.thread_radius"]),
    ("set_unknown_nested_deep", None, ["net.foo.bar=1"], ["net.foo"]),
]


def assert_bad_input(r, out, must_contain):
    msg = f"exit {r.returncode}\n--- stdout:\n{r.stdout}\n--- stderr:\n{r.stderr}"
    assert r.returncode == 2, "expected exit 2 (bad input); " + msg
    for s in must_contain:
        assert s in r.stderr, f"stderr does not name {s!r}; " + msg
    assert not out.exists(), f"{out} was created by a run that failed on bad input; " + msg
    assert not out.parent.exists(), f"{out.parent} was created by a run that failed on bad input; " + msg


def write_scenario(tmp_path, snippet, name="scenario.yaml"):
    p = tmp_path / name
    p.write_text(f"includes: [{json.dumps(str(DEFAULT_SCENARIO))}]\n" + snippet)
    return p


YAML_CASES = [c for c in BAD_CONFIGS if c[1] is not None]
SET_CASES = [c for c in BAD_CONFIGS if c[2] is not None]


@pytest.mark.parametrize("case_id,snippet,overrides,must", YAML_CASES, ids=[c[0] for c in YAML_CASES])
def test_bad_config_yaml(tmp_path, case_id, snippet, overrides, must):
    cfg = write_scenario(tmp_path, snippet)
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net(cfg, "--out", out), out, must)


@pytest.mark.parametrize("case_id,snippet,overrides,must", SET_CASES, ids=[c[0] for c in SET_CASES])
def test_bad_config_set(tmp_path, case_id, snippet, overrides, must):
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net(*sets(*overrides), "--out", out), out, must)


def test_bad_config_control(tmp_path):
    # The included-scenario file of test_bad_config_yaml with a good snippet runs: the bad cases
    # fail because of their snippet, not because of the file around it.
    cfg = write_scenario(tmp_path, "solver:\n  method: explicit\nduration: 0.01\n")
    out = tmp_path / "runs" / "x"
    r = run_net(cfg, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert (out / "corners.csv").is_file()


def test_bad_config_missing_file(tmp_path):
    cfg = tmp_path / "no_such_scenario.yaml"
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net(cfg, "--out", out), out, ["no_such_scenario.yaml"])


def test_bad_config_missing_include(tmp_path):
    cfg = tmp_path / "scenario.yaml"
    cfg.write_text("includes: [no_such_include.yaml]\n")
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net(cfg, "--out", out), out, ["includes", "no_such_include.yaml"])


@pytest.mark.parametrize("text", ["net: [a, b\n  c: :\n", "net:\n  side_length: 2\n   bad_indent: 1\n",
                                  "- a list\n- not a map\n"], ids=["unclosed_flow", "bad_indent", "top_level_list"])
def test_bad_config_malformed_yaml(tmp_path, text):
    cfg = tmp_path / "malformed.yaml"
    cfg.write_text(text)
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net(cfg, "--out", out), out, ["malformed.yaml"])


def test_bad_config_unknown_option(tmp_path):
    out = tmp_path / "runs" / "x"
    assert_bad_input(run_net("--no-such-option", "--out", out), out, ["--no-such-option"])


def test_bad_config_out_is_a_file(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("keep me\n")
    r = run_net(*sets("solver.method=explicit", "duration=0.01"), "--out", f)
    assert r.returncode == 2, r.stderr
    assert "--out" in r.stderr, r.stderr
    assert f.read_text() == "keep me\n"


# ----------------------------------------------------------------------------------------------
# cli.good_run
GOOD_SETS = sets("solver.method=explicit", "duration=0.05")
GOOD_ROWS = 51  # 1000 Hz over 0.05 s, t = 0 included


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("good") / "run"
    r = run_net(*GOOD_SETS, "--out", out)
    return r, out


def test_good_run_exit_and_files(good_run):
    r, out = good_run
    assert r.returncode == 0, f"stdout:\n{r.stdout}\nstderr:\n{r.stderr}"
    for f in OUTPUT_FILES:
        assert (out / f).is_file(), f"{f} missing from {out}: {sorted(p.name for p in out.iterdir())}"


def test_good_run_corners_csv(good_run):
    _, out = good_run
    first = (out / "corners.csv").read_text().splitlines()[0]
    assert first == CORNER_HEADER
    header, rows = read_corners(out / "corners.csv")
    assert len(rows) == GOOD_ROWS
    for k, row in enumerate(rows):
        assert len(row) == 13, f"row {k}: {len(row)} columns"
        assert all(math.isfinite(x) for x in row), f"row {k} not finite: {row}"
        assert row[0] == pytest.approx(k / 1000.0, abs=1e-12)
    assert rows[0][0] == 0.0
    assert rows[-1][0] == pytest.approx(0.05, abs=1e-12)
    # the net flies along +x: every corner is ahead of the muzzle at the end
    assert all(rows[-1][1 + 3 * c] > 0.5 for c in range(4)), rows[-1]


def test_good_run_nodes_npz(good_run):
    try:
        import numpy as np
    except ImportError:
        pytest.fail("numpy is needed to check nodes.npz: python3 -m pip install numpy")
    _, out = good_run
    with np.load(out / "nodes.npz") as z:
        assert set(z.files) >= {"t", "positions", "masses", "threads"}, z.files
        t, pos, masses, threads = z["t"], z["positions"], z["masses"], z["threads"]
    assert t.shape == (GOOD_ROWS,)
    assert pos.shape == (GOOD_ROWS, NUM_NODES, 3)
    assert masses.shape == (NUM_NODES,)
    assert threads.shape == (NUM_THREADS, 2) and threads.dtype == np.int32
    assert threads.min() >= 0 and threads.max() < NUM_NODES
    assert np.all(np.isfinite(pos)) and np.all(masses > 0)
    # corner mass c is node Ns^2 + c (net_model.h); corners.csv holds the same numbers
    _, rows = read_corners(out / "corners.csv")
    rows = np.array(rows)
    np.testing.assert_array_equal(t, rows[:, 0])
    np.testing.assert_array_equal(pos[:, NS * NS:, :].reshape(GOOD_ROWS, 12), rows[:, 1:])
    stats = json.loads((out / "stats.json").read_text())
    assert masses.sum() == pytest.approx(stats["total_mass_kg"], rel=1e-12)


def test_good_run_stats_json(good_run):
    _, out = good_run
    s = json.loads((out / "stats.json").read_text())
    assert s["status"]["status"] == "complete", s["status"]
    for k in SOLVER_STAT_KEYS:
        assert k in s["solver"], f"solver.{k} missing from stats.json: {sorted(s['solver'])}"
        assert isinstance(s["solver"][k], int) and s["solver"][k] >= 0, (k, s["solver"][k])
    assert s["solver"]["steps"] > 0 and s["solver"]["rhs_evals"] > 0
    assert isinstance(s["wall_seconds"], (int, float)) and s["wall_seconds"] >= 0
    assert s["outputs"] == GOOD_ROWS
    assert s["num_nodes"] == NUM_NODES
    assert s["num_threads"] == NUM_THREADS
    # the seed of the run is recorded: the scenario's (0 by default), or the one given
    assert s["seed"] == 0 and isinstance(s["seed"], int)


def test_good_run_seed_recorded(tmp_path):
    out = tmp_path / "run"
    r = run_net(*GOOD_SETS, "--set", "seed=12345678901", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "stats.json").read_text())["seed"] == 12345678901
    assert "seed: 12345678901" in (out / "config.resolved.yaml").read_text()


def test_good_run_reproducible_from_resolved_config(good_run, tmp_path):
    _, out = good_run
    again = tmp_path / "again"
    r = run_net(out / "config.resolved.yaml", "--out", again, "--quiet")
    assert r.returncode == 0, r.stderr
    assert (again / "corners.csv").read_bytes() == (out / "corners.csv").read_bytes(), \
        "re-running config.resolved.yaml did not reproduce corners.csv byte for byte"
    assert (again / "config.resolved.yaml").read_bytes() == (out / "config.resolved.yaml").read_bytes(), \
        "the resolved config of a resolved config differs from it"


# ----------------------------------------------------------------------------------------------
# cli.timeout: CVODE BDF + KLU needs minutes for 1 s of the default shot, so a 0.2 s wall-time
# limit always ends the run early.
def test_timeout_partial_trajectory_kept(tmp_path):
    out = tmp_path / "run"
    r = run_net(*sets("solver.method=bdf-klu", "duration=1.0", "solver.timeout=0.2"), "--out", out, "--quiet")
    assert r.returncode == 3, f"expected exit 3 (non-complete status), got {r.returncode}\n{r.stdout}\n{r.stderr}"
    s = json.loads((out / "stats.json").read_text())
    assert s["status"]["status"] == "timeout", s["status"]
    header, rows = read_corners(out / "corners.csv")
    assert header == CORNER_HEADER
    assert 1 <= len(rows) < 1001, f"{len(rows)} rows: expected a partial trajectory"
    assert rows[0][0] == 0.0
    assert all(rows[k + 1][0] > rows[k][0] for k in range(len(rows) - 1))
    assert s["status"]["t_reached"] == pytest.approx(rows[-1][0], abs=1e-9)
    assert (out / "config.resolved.yaml").is_file()


# ----------------------------------------------------------------------------------------------
# cli.golden: (file under test/cli/golden, --set overrides on the default scenario, rel, abs [m]).
# Each names its solver.method: the goldens do not follow changes of the scenario's default method.
# A value v matches its golden g when |v - g| <= abs + rel * |g|.
# Measured sensitivity: the fixed-step explicit shot is bit-reproducible, but it amplifies round-off
# once threads start going slack and taut (after about 0.06 s): a 1-ulp change of launch.speed moves
# the corners by 1e-4 m at 0.12 s and 6 mm at 0.3 s. The explicit golden therefore stops at 0.1 s,
# where a reordering of floating-point operations in the right-hand side (round-off ~1e-16) stays
# far below the 1e-9 tolerance while any change of the physics or of the launch does not.
# After an intended change: check that the other tests still pass, then regenerate.
REGEN_MARK = "NETCATCH_REGEN_GOLDEN: regenerated"
GOLDENS = [
    ("net_explicit_d0.1_r1000_corners.csv",
     ["solver.method=explicit", "output.rate_hz=1000", "duration=0.1"], 1e-9, 1e-9),
    ("net_bdfklu_d0.02_r1000_corners.csv",
     ["solver.method=bdf-klu", "duration=0.02", "output.rate_hz=1000"], 1e-6, 1e-9),
]


@pytest.mark.parametrize("golden,overrides,rel,abs_", GOLDENS, ids=[g[0].replace("_corners.csv", "") for g in GOLDENS])
def test_golden_corners(tmp_path, golden, overrides, rel, abs_):
    out = tmp_path / "run"
    r = run_net(*sets(*overrides), "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    got_path, gold_path = out / "corners.csv", GOLDEN_DIR / golden
    if os.environ.get("NETCATCH_REGEN_GOLDEN") == "1":
        # Regeneration checks nothing: it must never be reported as a pass. pytest reports it as a
        # failure; ctest (SKIP_REGULAR_EXPRESSION of cli.golden) as skipped.
        GOLDEN_DIR.mkdir(exist_ok=True)
        gold_path.write_bytes(got_path.read_bytes())
        pytest.fail(f"{REGEN_MARK} {gold_path}: review `git diff {GOLDEN_DIR}`, then rerun without "
                    "NETCATCH_REGEN_GOLDEN", pytrace=False)
    assert gold_path.is_file(), f"{gold_path} missing; regenerate with NETCATCH_REGEN_GOLDEN=1"
    gh, gold = read_corners(gold_path)
    h, got = read_corners(got_path)
    assert h == gh, f"header {h!r} != golden {gh!r}"
    assert len(got) == len(gold), f"{len(got)} rows, golden has {len(gold)}"
    columns = gh.split(",")
    worst, first = (0.0, None), None
    for k, (row, grow) in enumerate(zip(got, gold)):
        for j, (v, g) in enumerate(zip(row, grow)):
            ratio = abs(v - g) / (abs_ + rel * abs(g))
            if not math.isfinite(ratio):
                ratio = math.inf
            if ratio > 1.0 and first is None:
                first = (k, columns[j])
            if ratio > worst[0] or (ratio == math.inf and worst[1] is None):
                worst = (ratio, (k, columns[j], v, g))
    ratio, where = worst
    if ratio > 1.0:
        k, col, v, g = where
        pytest.fail(f"{golden}: worst difference at row {k} (t = {gold[k][0]}), column {col}: "
                    f"got {v!r}, golden {g!r}, |diff| = {abs(v - g):.3e} = {ratio:.3g} x the tolerance "
                    f"(rel {rel:g}, abs {abs_:g} m); first out of tolerance at row {first[0]} "
                    f"(t = {gold[first[0]][0]}), column {first[1]}. If the change is intended, regenerate "
                    f"with NETCATCH_REGEN_GOLDEN=1 (see the top of {Path(__file__).name}).")


def test_good_run_plot_script(good_run, tmp_path):
    """apps/plot_net.py (the picture of `bootstrap.sh run`) draws a real run headless."""
    pytest.importorskip("matplotlib")
    _, out = good_run
    png = tmp_path / "net.png"
    r = subprocess.run([sys.executable, str(REPO / "apps" / "plot_net.py"), str(out), "--png", str(png)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
