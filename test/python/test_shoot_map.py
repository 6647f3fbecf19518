"""netcatch.shoot_map (issue 14, D1): the capture map as a DataFrame, the same numbers as the CLI's
map.csv (same code, net/shoot_map.h), bad grids raising ConfigError naming the argument; the flip study
(apps/study_flips.py, D3) reproducing a CLI map's verdicts and counting its flips from its own rows."""
import os
import subprocess

import numpy as np
import pytest

import netcatch

pd = pytest.importorskip("pandas")
ARGS = dict(range="6", offset="-0.4:0.4:3", height=0, jobs=2)


@pytest.fixture(scope="module")
def small():
    return netcatch.shoot_map(**ARGS, duration=0.6)


def test_shoot_map_is_a_dataframe_with_the_ranges(small):
    m = small
    assert isinstance(m, pd.DataFrame) and len(m) == 3
    assert list(m.columns)[:3] == ["range_m", "offset_m", "height_m"]
    assert set(m["outcome"]) <= {"captured", "grazed", "missed"}
    rg = m.attrs["ranges"]
    assert list(rg["range_m"]) == [6.0] and int(rg["points"][0]) == 3
    assert int(rg["captured"][0]) == int((m["outcome"] == "captured").sum())
    # The target sits at the aim point plus its offset along y (a gun along +x).
    assert np.allclose(m["y_m"] - m["offset_m"], rg["aim_y_m"][0], atol=1e-12)
    assert np.allclose(m["z_m"], rg["aim_z_m"][0], atol=1e-12)
    assert m.attrs["timing"]["jobs"] == 2 and m.attrs["shots"] == 3


def test_shoot_map_contact_depth_is_each_points_shot(small):
    # map.csv's max_penetration_m / pierced_queries (the warning's source) are the contact depth of the
    # point's own shot: netcatch.shoot at the map's launch position gives the same figures.
    touched = small[small["first_contact_s"].notna()]
    assert len(touched) > 0, "a map with contact"
    for _, row in touched.iterrows():
        shot = netcatch.shoot(overrides={"duration": 0.6, "target.position": [row["x0_m"], row["y0_m"], row["z0_m"]]})
        assert shot["verdict"]["outcome"] == row["outcome"]
        assert shot["stats"]["contact"]["max_penetration"] == row["max_penetration_m"]
        assert shot["stats"]["contact"]["pierced_queries"] == row["pierced_queries"]
    assert (small.loc[small["first_contact_s"].isna(), "max_penetration_m"] == 0).all()


def test_shoot_map_equals_the_cli(small, tmp_path):
    cli = os.environ.get("NETCATCH_CLI")
    if not cli:
        pytest.skip("NETCATCH_CLI not set (the netcatch program)")
    out = tmp_path / "map"
    r = subprocess.run([cli, "shoot", "map", "--range", "6", "--offset", "-0.4:0.4:3", "--set", "duration=0.6",
                        "--jobs", "1", "--no-plots", "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    c = pd.read_csv(out / "map.csv", keep_default_na=False)
    assert list(c["outcome"]) == list(small["outcome"])
    for col in ("x_m", "y_m", "z_m", "t_arrival_s", "capture_probability"):
        assert np.array_equal(c[col].to_numpy(float), small[col].to_numpy(float)), col
    touched = small["first_contact_s"].notna().to_numpy()
    assert np.array_equal(pd.to_numeric(c["first_contact_s"]).to_numpy()[touched],
                          small["first_contact_s"].to_numpy()[touched])


@pytest.mark.parametrize("kw,name", [(dict(range="8:4:3"), "range"), (dict(offset=(0.5, -0.5, 3)), "offset"),
                                     (dict(height="0:1:0"), "height"), (dict(range="40"), "range")])
def test_shoot_map_bad_grid_names_the_argument(kw, name):
    args = dict(ARGS)
    args.update(kw)
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.shoot_map(**args)
    assert e.value.key == name, str(e.value)


def test_suspicious_launch_warns_once_and_runs():
    """Issue 14, D6: launch.speed raised alone leaves the corner masses slower than the knots: a
    UserWarning naming both keys; the shot still runs."""
    import warnings

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = netcatch.net_shot(overrides={"launch.speed": 25}, duration=0.02)
    msgs = [str(x.message) for x in w if issubclass(x.category, UserWarning)]
    assert len(msgs) == 1 and "launch.corner_speed" in msgs[0] and "launch.speed" in msgs[0], msgs
    assert r["status"]["status"] == "complete"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the default launch warns about nothing
        netcatch.net_shot(duration=0.02)


def test_flip_study_reproduces_the_map_and_counts_its_flips(tmp_path):
    # apps/study_flips.py (D3) on a two-point CLI map (5 m: the aim point, captured, and 0.75 m off, grazed):
    # its base shots (Python netcatch.shoot at map.csv's launch positions) must give map.csv's verdicts,
    # and flips.json must count exactly the twins whose captured-or-not differs from the base in twins.csv.
    import csv
    import json
    import sys
    from pathlib import Path
    cli = os.environ.get("NETCATCH_CLI")
    if not cli:
        pytest.skip("NETCATCH_CLI not set (the netcatch program)")
    m = tmp_path / "map"
    # (the drag-free shot, where 0.75 m off at 5 m grazes; the default net in air captures there, 2026-12-25)
    drag_free = Path(__file__).resolve().parents[2] / "data" / "scenarios" / "shoot_drag_free.yaml"
    r = subprocess.run([cli, "shoot", "map", str(drag_free), "--range", "5", "--offset", "0:0.75:2", "--jobs", "1", "--no-plots",
                        "--quiet", "--out", str(m)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    study = Path(__file__).resolve().parents[2] / "apps" / "study_flips.py"
    out = tmp_path / "study"
    r = subprocess.run([sys.executable, str(study), str(m), "--out", str(out), "--jobs", "1"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    mapped = {float(row["offset_m"]): row["outcome"] for row in csv.DictReader(open(m / "map.csv"))}
    assert set(mapped.values()) == {"captured", "grazed"}, mapped  # the two verdicts this test relies on
    rows = list(csv.DictReader(open(out / "twins.csv")))
    assert len(rows) == 2 * 7
    base = {float(x["offset_m"]): x["outcome"] for x in rows if x["twin"] == "base"}
    assert base == mapped
    summary = json.loads((out / "flips.json").read_text())
    for p in summary["by_point"]:
        mine = [x for x in rows if float(x["offset_m"]) == p["offset_m"] and x["twin"] != "base"]
        differ = {x["twin"] for x in mine if (x["outcome"] == "captured") != (p["base_outcome"] == "captured")}
        assert set(p["flips"]) == differ
        assert p["twins_captured"] == sum(x["outcome"] == "captured" for x in mine)
