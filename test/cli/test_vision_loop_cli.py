"""Regression tests of the pursuit loop with vision bearings (`sensing.model: vision`, issue 5 item 7).

One ctest per group of functions test_<group>_* (test/cli/CMakeLists.txt):
    cli.vision_loop_bad    bad sensing.vision keys: exit 2, the key named, no output folder (run and batch)
    cli.vision_loop_run    a few seconds of paper_field with vision: exit 0, valid bearings near the truth,
                           same seed => identical logs, batch --jobs 2 == --jobs 1
    cli.vision_loop_bench  bench vision-loop --quick --json: the figures are written
By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_vision_loop_cli.py -q
"""

import bisect
import csv
import json
import math
import subprocess

import pytest

from cli_common import netcatch_bin

VISION = ["--set", "sensing.model=vision"]


def run(*args, timeout=600):
    return subprocess.run([netcatch_bin(), *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def sets(*pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


BAD = [
    ("width", ["sensing.vision.camera.width=8"], "sensing.vision.camera.width"),
    ("hfov", ["sensing.vision.camera.hfov_deg=abc"], "sensing.vision.camera.hfov_deg"),
    ("unknown", ["sensing.vision.zoom=3"], "sensing.vision.zoom"),
    ("neighbours", ["sensing.vision.neighbours=psychic"], "sensing.vision.neighbours"),
    ("noise", ["sensing.vision.pixel_noise_px=-0.5"], "sensing.vision.pixel_noise_px"),
    ("missing_settings", ["sensing.vision.settings=scenarios/nope.yaml"], "sensing.vision.settings"),
]


@pytest.mark.parametrize("case_id,overrides,must", BAD, ids=[c[0] for c in BAD])
@pytest.mark.parametrize("cmd", ["run", "batch"])
def test_vision_loop_bad_keys(tmp_path, cmd, case_id, overrides, must):
    out = tmp_path / "out"
    extra = ["--trials", "2"] if cmd == "batch" else []
    r = run(cmd, "paper_field", *VISION, *sets(*overrides), "--out", out, *extra)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert must in r.stderr, r.stderr
    assert not out.exists(), "a bad scenario must leave no output folder"


def test_vision_loop_bad_settings_file(tmp_path):
    bad = tmp_path / "bad_vision.yaml"
    bad.write_text("detector:\n  levels: 0\n")
    out = tmp_path / "out"
    r = run("run", "paper_field", *VISION, *sets(f"sensing.vision.settings={bad}"), "--out", out)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "sensing.vision.settings" in r.stderr and "detector.levels" in r.stderr, r.stderr
    assert not out.exists()


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


SHORT = sets("duration=3.5")


@pytest.fixture(scope="module")
def vision_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("vloop")
    a, b = base / "a", base / "b"
    ra = run("run", "paper_field", *VISION, *SHORT, "--out", a, "--no-plots")
    rb = run("run", "paper_field", *VISION, *SHORT, "--out", b, "--no-plots")
    return ra, rb, a, b


def test_vision_loop_run_exits_0_with_valid_bearings(vision_runs):
    ra, _, a, _ = vision_runs
    assert ra.returncode == 0, (ra.stdout, ra.stderr)
    assert "model: vision" in (a / "config.resolved.yaml").read_text()
    inputs = read_csv(a / "inputs.csv")
    target = read_csv(a / "target.csv")
    t_target = [float(r["t"]) for r in target]
    valid = [r for r in inputs if r["valid"] == "1"]
    # 3 pursuers on the ground 20 m from the target at 12 m; their gimbals find it in about 2 s
    # (it starts above the 60 x 47 deg image) and keep it: most bearings of the last second are valid.
    late = [r for r in inputs if float(r["t"]) >= 2.5]
    assert {r["pursuer"] for r in valid} == {"0", "1", "2"}
    assert sum(r["valid"] == "1" for r in late) >= 0.8 * len(late), (len(late), len(valid))
    errors = []
    for r in valid:
        t = float(r["t_measured"])
        tgt = target[min(bisect.bisect_left(t_target, t - 1e-9), len(target) - 1)]
        d = [float(tgt[k]) - float(r[c]) for k, c in (("px", "px"), ("py", "py"), ("pz", "pz"))]
        n = math.sqrt(sum(x * x for x in d))
        g = [float(r[k]) for k in ("gx", "gy", "gz")]
        errors.append(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(d, g)) / n))))
        assert abs(float(r["t"]) - t - 0.1) < 1e-6, "sensing.latency (0.1 s) applies to vision bearings"
    errors.sort()
    assert errors[len(errors) // 2] < 5e-3, errors[len(errors) // 2]  # the image bearings, not synthetic 10 mrad


def test_vision_loop_run_same_seed_identical(vision_runs):
    _, rb, a, b = vision_runs
    assert rb.returncode == 0
    for f in ("inputs.csv", "estimates.csv", "pursuers.csv", "events.csv"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f


def test_vision_loop_run_batch_threads(tmp_path):
    rows = {}
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        r = run("batch", "paper_field", *VISION, *sets("duration=3", "pursuers.count=2"), "--trials", 2, "--jobs", jobs,
                "--out", out, "--quiet")
        assert r.returncode == 0, (r.stdout, r.stderr)
        s = json.loads((out / "summary.json").read_text())
        rows[jobs] = [{k: v for k, v in row.items() if k != "wall_seconds"} for row in s["per_trial"]]
    assert rows[1] == rows[2]
    assert len({row["mean_position_error"] for row in rows[1]}) == 2  # two seeds, two different runs


def test_vision_loop_bench_quick(tmp_path):
    j = tmp_path / "bench.json"
    r = run("bench", "vision-loop", "--quick", "--json", j)
    assert r.returncode == 0, (r.stdout, r.stderr)
    assert "real time" in r.stdout
    d = json.loads(j.read_text())
    for k in ("real_time_factor", "frames", "detection_rate", "render_ms_per_frame", "detect_ms_per_frame",
              "bearing_error_median_rad"):
        assert k in d["vision"], k
    assert d["vision"]["frames"] > 0 and d["vision"]["real_time_factor"] > 0
    assert d["synthetic"]["real_time_factor"] > 0
