"""Regression tests of `netcatch vision eval|dataset` and `netcatch bench vision` (label `regression`).

One ctest per group of functions named test_<group>_* (test/cli/CMakeLists.txt):
    cli.vision_bad_config   bad input: exit 2, the key path named, no output folder
    cli.vision_good_run     a small eval and dataset: files, formats, reproducibility, the plot script
    cli.vision_bench        bench vision --quick --json: the figures are written
By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_vision_cli.py -q
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cli_common import netcatch_bin

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SMALL = ["scenes.sequences=2", "scenes.frames=4", "camera.width=320", "camera.height=240",
         "camera.hfov_deg=40", "eval.example_frames=2"]
SUMMARY_KEYS = ("recall", "precision", "bearing_error_median_rad", "bearing_error_p95_rad", "render_fps",
                "detect_fps", "per_size")


def run(*args, timeout=600):
    return subprocess.run([netcatch_bin(), *map(str, args)], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def sets(pairs):
    out = []
    for p in pairs:
        out += ["--set", p]
    return out


BAD = [
    ("unknown_key", ["detector.foo=1"], "detector.foo"),
    ("wrong_type", ["camera.width=abc"], "camera.width"),
    ("out_of_range", ["camera.hfov_deg=200"], "camera.hfov_deg"),
    ("negative_noise", ["bearing.pixel_noise_px=-1"], "bearing.pixel_noise_px"),
    ("cross_field_thresholds", ["detector.low_threshold=50"], "detector.low_threshold"),
    ("even_median", ["detector.background_median=4"], "detector.background_median"),
    ("backend", ["render.backend=vulkan"], "render.backend"),
    ("missing_mesh", ["render.target_mesh=meshes/nope.obj"], "render.target_mesh"),
    ("colour", ["render.target_color=[0.5, 2, 0]"], "render.target_color"),
    ("ranges", ["scenes.range_max=2"], "scenes.range_max"),
    ("pursuers_in_view", ["scenes.pursuers=2", "scenes.pursuers_in_view=2"], "scenes.pursuers_in_view"),
]


@pytest.mark.parametrize("cmd", ["eval", "dataset"])
@pytest.mark.parametrize("case_id,overrides,key", BAD, ids=[b[0] for b in BAD])
def test_vision_bad_config_set(tmp_path, cmd, case_id, overrides, key):
    out = tmp_path / "out" / "run"
    r = run("vision", cmd, *sets(overrides), "--out", out)
    assert r.returncode == 2, (case_id, r.returncode, r.stderr)
    assert key in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_vision_bad_config_yaml_file(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(f"includes: [{REPO / 'data' / 'scenarios' / 'vision_default.yaml'}]\ndetector:\n  levels: 0\n")
    out = tmp_path / "out"
    r = run("vision", "eval", cfg, "--out", out)
    assert r.returncode == 2 and "detector.levels" in r.stderr, r.stderr
    assert not out.exists()


def test_vision_bad_config_frames(tmp_path):
    r = run("vision", "dataset", "--frames", 0, "--out", tmp_path / "out")
    assert r.returncode == 2 and "--frames" in r.stderr
    assert not (tmp_path / "out").exists()


def test_vision_bad_config_control(tmp_path):
    # The same small run without the bad key succeeds (so the table above tests the key, not the run).
    r = run("vision", "eval", *sets(SMALL), "--out", tmp_path / "ok", "--quiet")
    assert r.returncode == 0, r.stderr


@pytest.fixture(scope="module")
def eval_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("vision")
    outs = []
    for k in range(2):
        out = d / f"eval{k}"
        r = run("vision", "eval", *sets(SMALL), "--out", out)
        assert r.returncode == 0, r.stderr
        outs.append(out)
    return outs


def test_vision_good_run_files(eval_runs):
    out = eval_runs[0]
    for f in ("config.resolved.yaml", "frames.csv", "summary.json"):
        assert (out / f).is_file(), f
    assert len(list((out / "examples").glob("*.png"))) == 2
    s = json.loads((out / "summary.json").read_text())
    for k in SUMMARY_KEYS:
        assert k in s, k
    assert s["frames"] == 8
    assert 0 <= s["recall"] <= 1 and 0 <= s["precision"] <= 1
    assert s["render_fps"] > 0 and s["detect_fps"] > 0
    assert sum(r["frames_target_visible"] for r in s["per_size"]) == s["frames_target_visible"]
    rows = (out / "frames.csv").read_text().splitlines()
    assert rows[0].startswith("sequence,frame,sky,range_m,target_visible,target_size_px")
    assert len(rows) == 1 + 8


def test_vision_good_run_reproducible(eval_runs):
    a, b = eval_runs
    assert (a / "frames.csv").read_bytes() == (b / "frames.csv").read_bytes()
    sa, sb = (json.loads((x / "summary.json").read_text()) for x in (a, b))
    for s in (sa, sb):
        s.pop("render_fps")
        s.pop("detect_fps")
    assert sa == sb
    for png in (a / "examples").glob("*.png"):
        assert png.read_bytes() == (b / "examples" / png.name).read_bytes()
    # The resolved config runs again to the same frames.
    c = a.parent / "again"
    r = run("vision", "eval", a / "config.resolved.yaml", "--out", c, "--quiet")
    assert r.returncode == 0, r.stderr
    assert (c / "frames.csv").read_bytes() == (a / "frames.csv").read_bytes()


def test_vision_good_run_dataset(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"ds{k}"
        r = run("vision", "dataset", *sets(SMALL), "--frames", 5, "--out", out)
        assert r.returncode == 0, r.stderr
        outs.append(out)
    out = outs[0]
    images = sorted((out / "images").glob("*.png"))
    labels = sorted((out / "labels").glob("*.txt"))
    assert [p.stem for p in images] == [f"{i:06d}" for i in range(5)] == [p.stem for p in labels]
    targets = 0
    for lab in labels:
        for line in lab.read_text().splitlines():
            cls, cx, cy, w, h = line.split()
            assert cls in ("0", "1")
            targets += cls == "0"
            for v in (cx, cy, w, h):
                assert 0.0 <= float(v) <= 1.0, line
            assert float(w) > 0 and float(h) > 0
    assert targets >= 4  # the target is in (nearly) every frame
    y = (out / "dataset.yaml").read_text()
    assert "names: [target, pursuer]" in y and "train: images" in y and "nc: 2" in y
    for p in images:
        assert p.read_bytes() == (outs[1] / "images" / p.name).read_bytes()


def test_vision_good_run_plot_script(eval_runs):
    pytest.importorskip("matplotlib")
    pytest.importorskip("numpy")
    r = subprocess.run([sys.executable, str(REPO / "apps" / "plot_vision.py"), str(eval_runs[0])],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (eval_runs[0] / "recall_vs_size.png").stat().st_size > 1000
    assert (eval_runs[0] / "bearing_error.png").stat().st_size > 1000


def test_vision_bench_quick_json(tmp_path):
    j = tmp_path / "bench.json"
    r = run("bench", "vision", "--quick", "--json", j)
    assert r.returncode == 0, r.stderr
    d = json.loads(j.read_text())
    for k in ("render_640x480_fps", "render_1280x720_fps", "detect_local_320_fps", "detect_global_1280x720_fps"):
        assert d[k] > 0, k
    assert d["lp_num_threads"] == "1"
