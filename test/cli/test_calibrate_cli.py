"""`netcatch net calibrate MEASURED.yaml [CONFIG]` end to end (issue 9 D5; label `regression`).

Run by ctest (test/cli/CMakeLists.txt) as cli.calibrate_bad and cli.calibrate_good:
    calibrate_bad   every impossible or incomplete measurement (a missing value, a negative area, an
                    opening time of 0, lists of different lengths, a mouth wider than the net, corners
                    farther apart than the net's diagonal, more free parameters than figures, a free
                    parameter the config does not use, an unknown key) exits 2 naming its key, and
                    nothing is written
    calibrate_good  a synthetic film of a netcatch shot (default scenario, spread 28 deg, corner speed
                    23.3 m/s, recorded at 10 kHz) fits from the default launch (exit 0) back to its
                    launch within the issue's goal (1 deg, 2 %) and 3 reported sigmas; the fit, the
                    residuals and the uncertainties are printed; calibrated.yaml holds every key with
                    the fitted ones commented, and `netcatch net` runs it and gives the fitted shot's
                    figures; the shipped example data/calibration/measured_example.yaml runs

By hand: NETCATCH_BIN=build/apps/netcatch python3 -m pytest test/cli/test_calibrate_cli.py -q
"""

import csv
import json

import pytest
import yaml

from cli_common import REPO, nc

EXAMPLE = REPO / "data" / "calibration" / "measured_example.yaml"

run = nc  # `netcatch ARGS...`


def example():
    return yaml.safe_load(EXAMPLE.read_text())


def edited(tmp_path, name, edit):
    doc = example()
    edit(doc)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def drop(section, key):
    return lambda d: d[section].pop(key)


def put(section, key, value):
    return lambda d: d[section].__setitem__(key, value)


BAD = [
    # name, edit of the example, key named, extra args
    ("missing_time", drop("measured", "time_to_max_opening"), "measured.time_to_max_opening", []),
    ("missing_area", drop("measured", "max_mouth_area"), "measured.max_mouth_area", []),
    ("missing_sigma", drop("sigma", "distance_to_max_opening"), "sigma.distance_to_max_opening", []),
    ("negative_area", put("measured", "max_mouth_area", -3.0), "measured.max_mouth_area", []),
    ("zero_time", put("measured", "time_to_max_opening", 0), "measured.time_to_max_opening", []),
    ("negative_distance", put("measured", "distance_to_max_opening", -1), "measured.distance_to_max_opening", []),
    ("text_area", put("measured", "max_mouth_area", "big"), "measured.max_mouth_area", []),
    ("lengths", lambda d: d["measured"]["corner_separation"].pop(), "measured.corner_separation", []),
    ("wider_than_net", put("measured", "max_mouth_area", 40.0), "measured.max_mouth_area", []),
    ("corners_too_far", lambda d: d["measured"]["corner_separation"].__setitem__(0, 30.0),
     "measured.corner_separation[0]", []),
    ("too_many_free", lambda d: (d["measured"].pop("corner_separation"), d["measured"].pop("corner_separation_times"),
                                 d["fit"].__setitem__("free", ["launch.spread_angle_deg", "launch.corner_speed",
                                                               "launch.speed", "net.drag_coefficient"])),
     "fit.free", []),
    ("unknown_free", put("fit", "free", ["launch.fold_scale"]), "fit.free[0]", []),
    ("unused_drag", put("fit", "free", ["net.drag_coefficient"]), "fit.free", ["--set", "net.drag_model=none"]),
    ("unknown_key", put("measured", "mouth_width", 2.0), "measured.mouth_width", []),
    ("centre_lengths", lambda d: d["measured"].update(centre_distance_times=[0.02, 0.04], centre_distance=[0.4]),
     "measured.centre_distance", []),
    ("centre_without_sigma", lambda d: d["measured"].update(centre_distance_times=[0.02], centre_distance=[0.4]),
     "sigma.centre_distance", []),
]


@pytest.mark.parametrize("name,edit,key,extra", BAD, ids=[b[0] for b in BAD])
def test_calibrate_bad_measurement(tmp_path, name, edit, key, extra):
    meas = edited(tmp_path, name, edit)
    out = tmp_path / "out"
    r = run("net", "calibrate", meas, *extra, "--out", out, "--quiet")
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert key in r.stderr, r.stderr
    assert "nothing written" in r.stderr, r.stderr
    assert not out.exists()
    assert list(tmp_path.glob("out*")) == []


def test_calibrate_bad_missing_file(tmp_path):
    out = tmp_path / "out"
    r = run("net", "calibrate", tmp_path / "absent.yaml", "--out", out)
    assert r.returncode == 2 and "absent.yaml" in r.stderr, r.stderr
    assert not out.exists()


TRUTH = {"launch.spread_angle_deg": 28.0, "launch.corner_speed": 23.3}


def synthetic_measurement(tmp, free):
    """A film of a netcatch shot: the default scenario with the TRUTH launch, recorded at 10 kHz,
    read off as a designer would (opening.csv, stats.json and the edge knots of nodes.npz)."""
    import numpy as np
    shot = tmp / "truth"
    sets = [x for k, v in TRUTH.items() for x in ("--set", f"{k}={v}")]
    r = run("net", *sets, "--set", "duration=0.4", "--set", "output.rate_hz=10000", "--out", shot, "--quiet")
    assert r.returncode == 0, r.stderr
    ns = yaml.safe_load((shot / "config.resolved.yaml").read_text())["net"]["nodes_per_side"]
    opening = json.loads((shot / "stats.json").read_text())["opening"]
    with open(shot / "opening.csv", newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        rows = [dict(zip(head, map(float, x))) for x in reader]
    k = round(opening["t_at_max_s"] * 10000)
    edge = [a * ns + b for a in range(ns) for b in range(ns) if a in (0, ns - 1) or b in (0, ns - 1)]
    mouth = float(np.load(shot / "nodes.npz")["positions"][k, edge, 0].mean())  # axis +x, muzzle at 0
    times = [round(0.02 * i, 2) for i in range(1, 9) if 0.02 * i <= opening["t_at_max_s"]]
    doc = {"measured": {"time_to_max_opening": opening["t_at_max_s"], "distance_to_max_opening": mouth,
                        "max_mouth_area": opening["max_mouth_area_m2"], "corner_separation_times": times,
                        "corner_separation": [rows[round(t * 10000)]["corner_diagonal_m"] for t in times]},
           "sigma": {"time_to_max_opening": 0.001, "distance_to_max_opening": 0.02, "max_mouth_area": 0.02,
                     "corner_separation": 0.01},
           "fit": {"free": free}}
    p = tmp / "measured.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("calibrate")
    meas = synthetic_measurement(tmp, list(TRUTH))
    out = tmp / "fit"
    r = run("net", "calibrate", meas, "--out", out)
    return meas, out, r


def test_calibrate_good_fit_prints_recovers_and_converges(fitted):
    meas, out, r = fitted
    assert r.returncode == 0, (r.stdout, r.stderr)
    for text in ["parameter", "fitted", "+- sigma", "residual", "jitter", "correlation", "chi^2"]:
        assert text in r.stdout, r.stdout
    fit = json.loads((out / "fit.json").read_text())
    assert fit["converged"] and fit["identified"], fit["stop"]
    assert [p["key"] for p in fit["parameters"]] == list(TRUTH)
    for p in fit["parameters"]:
        assert p["sigma"] > 0 and not p["at_bound"], p
        truth = TRUTH[p["key"]]
        # The goal (1 deg, 2 %) and the reported uncertainty (3 sigma).
        tol = 1.0 if p["key"].endswith("_deg") else 0.02 * truth
        assert abs(p["value"] - truth) < tol, p
        assert abs(p["value"] - truth) < 3 * p["sigma"], p
    assert fit["chi2"] < fit["chi2_start"] / 100
    for x in fit["residuals"]:
        assert abs(x["normalised"]) < 3.0, x


def test_calibrate_good_file_runs_and_reproduces_the_fit(fitted, tmp_path):
    meas, out, _ = fitted
    text = (out / "calibrated.yaml").read_text()
    cfg = yaml.safe_load(text)
    fit = json.loads((out / "fit.json").read_text())
    for p in fit["parameters"]:
        section, key = p["key"].split(".")
        assert cfg[section][key] == pytest.approx(p["value"], rel=1e-12), p
        line = next(line for line in text.splitlines() if line.strip().startswith(key + ":"))
        assert "fitted:" in line and "+-" in line, line
    # `netcatch net` runs the calibrated file; its keys are every key of a resolved config.
    net = tmp_path / "net"
    r = run("net", out / "calibrated.yaml", "--set", f"duration={fit['shot_duration_s']}", "--out", net, "--quiet")
    assert r.returncode == 0, r.stderr
    resolved = yaml.safe_load((net / "config.resolved.yaml").read_text())
    for section in ("net", "launch", "solver", "output"):
        assert set(resolved[section]) == set(cfg[section]), section
    # Its shot is the fit's "fitted_shot": the widest 1 ms sample within one sample of the refined
    # peak, the corner diagonal at a sample time exactly the fit's.
    with open(net / "opening.csv", newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        rows = [dict(zip(head, map(float, x))) for x in reader]
    widest = max(rows, key=lambda x: x["mouth_area_m2"])
    shot = {x["name"]: x["fitted_shot"] for x in fit["residuals"]}
    assert widest["t_s"] == pytest.approx(shot["time_to_max_opening"], abs=1.0e-3)
    assert widest["mouth_area_m2"] == pytest.approx(shot["max_mouth_area"], rel=2e-3)
    for t in yaml.safe_load(meas.read_text())["measured"]["corner_separation_times"]:
        row = rows[round(t * 1000)]
        assert row["t_s"] == pytest.approx(t, abs=1e-9)
        assert row["corner_diagonal_m"] == pytest.approx(shot[f"corner_separation@{t:g}s"], abs=1e-9)


def test_calibrate_good_shipped_example_runs(tmp_path):
    # The shipped example is a film of the drag-free net (its header): fitted with that net's
    # scenario, as its header says, it converges (exit 0) near the launch it was filmed at.
    out = tmp_path / "ex"
    r = run("net", "calibrate", EXAMPLE, REPO / "data" / "scenarios" / "net_drag_free.yaml", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert (out / "calibrated.yaml").is_file()
    fit = json.loads((out / "fit.json").read_text())
    assert fit["converged"], fit["stop"]
    got = {p["key"]: p["value"] for p in fit["parameters"]}
    assert abs(got["launch.spread_angle_deg"] - 28.0) < 1.0, got
    assert abs(got["launch.corner_speed"] - 23.3) < 0.02 * 23.3, got
