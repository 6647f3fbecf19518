"""The config schema from Python: defaults, describe, the three override forms, and bad input
raising netcatch.ConfigError (a ValueError) that names the key, the value and what was expected,
with the same text as the `netcatch net` CLI."""
import os
import subprocess

import numpy as np
import pytest

import netcatch
from conftest import small_config


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out


def test_defaults_are_the_in_class_defaults():
    d = netcatch.defaults()
    assert set(d) == {"net", "launch", "gravity", "duration", "solver", "output", "seed"}
    assert d["net"]["nodes_per_side"] == 19 and isinstance(d["net"]["nodes_per_side"], int)
    assert d["net"]["thread_radius"] == 0.0005
    assert d["net"]["first_natural_frequency"] == "auto"
    assert d["net"]["drag_model"] == "paper"
    assert d["launch"]["direction"] == [1.0, 0.0, 0.0]
    assert d["gravity"] == [0.0, 0.0, -9.81]
    assert d["solver"]["method"] == "explicit"
    assert d["output"]["nodes"] is True
    assert d["seed"] == 0
    # A fresh dict each call (mutating one does not change the next).
    d["net"]["nodes_per_side"] = 3
    assert netcatch.defaults()["net"]["nodes_per_side"] == 19


def test_describe_matches_defaults():
    rows = netcatch.describe()
    flat = flatten(netcatch.defaults())
    assert [r[0] for r in rows] == list(flat)
    for key, default, unit, doc in rows:
        assert flat[key] == default
        assert isinstance(unit, str) and unit
        assert isinstance(doc, str) and doc
    units = {r[0]: r[2] for r in rows}
    assert units["net.thread_radius"] == "m"
    assert units["net.young_modulus"] == "Pa"
    assert units["duration"] == "s"
    assert units["output.rate_hz"] == "Hz"


def test_drag_free_net_matches_the_in_class_defaults():
    # data/nets/drag_free.yaml (the default net until 2026-12-25) equals the in-class NetParams defaults;
    # the default net (data/nets/default.yaml, issue 9 D2) is it in air with 250 g weights and nylon damping.
    assert netcatch.resolve_config("net_drag_free")["net"] == netcatch.defaults()["net"]
    got, base = netcatch.resolve_config()["net"], netcatch.defaults()["net"]
    assert {k for k in got if got[k] != base[k]} == {"drag_model", "drag_coefficient", "corner_mass", "corner_radius",
                                                     "damping_ratio", "first_natural_frequency"}, got
    assert got["drag_model"] == "air" and got["corner_mass"] == 0.25


def test_defaults_dict_is_a_valid_config():
    assert netcatch.resolve_config(netcatch.defaults()) == netcatch.defaults()


def test_three_override_forms_agree():
    base = {"net": {"nodes_per_side": 7}}
    as_dict = netcatch.resolve_config(base, {"solver.method": "explicit", "launch.direction": [1, 0, 1],
                                             "net.first_natural_frequency": 300.0, "seed": 2**63 + 5})
    as_text = netcatch.resolve_config(base, ["solver.method=explicit", "launch.direction=[1, 0, 1]",
                                             "net.first_natural_frequency=300", f"seed={2**63 + 5}"])
    as_kwargs = netcatch.resolve_config(base, solver__method="explicit", launch={"direction": (1, 0, 1)},
                                        net__first_natural_frequency=300, seed=2**63 + 5)
    nested = netcatch.resolve_config(base, {"solver": {"method": "explicit"}, "launch": {"direction": [1, 0, 1]},
                                            "net": {"first_natural_frequency": 300}, "seed": 2**63 + 5})
    assert as_dict == as_text == as_kwargs == nested
    one = netcatch.resolve_config(base, "solver.method=explicit")  # a single "key=value" string
    assert one["solver"]["method"] == "explicit"
    assert as_dict["solver"]["method"] == "explicit"
    assert as_dict["launch"]["direction"] == [1.0, 0.0, 1.0]
    assert as_dict["net"]["first_natural_frequency"] == 300.0
    assert as_dict["net"]["nodes_per_side"] == 7  # a nested override keeps the section's other keys
    assert as_dict["seed"] == 2**63 + 5


def test_overrides_apply_after_config_and_kwargs_last():
    d = netcatch.resolve_config({"duration": 0.5}, {"duration": 0.25}, duration=0.125)
    assert d["duration"] == 0.125


def test_numpy_values_are_accepted():
    d = netcatch.resolve_config(overrides={"launch.direction": np.array([0.0, 1.0, 1.0]),
                                           "net.nodes_per_side": np.int64(9),
                                           "duration": np.float64(0.3),
                                           "output.nodes": np.bool_(False)})
    assert d["launch"]["direction"] == [0.0, 1.0, 1.0]
    assert d["net"]["nodes_per_side"] == 9
    assert d["duration"] == 0.3
    assert d["output"]["nodes"] is False


def test_floats_round_trip_exactly():
    x = 0.1 + 0.2  # 0.30000000000000004
    assert netcatch.resolve_config(overrides={"duration": x})["duration"] == x
    assert netcatch.resolve_config({"duration": x})["duration"] == x


def test_string_values_are_not_parsed_as_yaml():
    # In a dict a str is a string (here the wrong type), unlike the YAML text of "key=value".
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.resolve_config(overrides={"launch.direction": "[1, 0, 1]"})
    assert e.value.key == "launch.direction"
    assert netcatch.resolve_config(overrides=["launch.direction=[1, 0, 1]"])["launch"]["direction"] == [1.0, 0.0, 1.0]
    with pytest.raises(netcatch.ConfigError, match="'null' is not one of"):
        netcatch.resolve_config(overrides={"solver.method": "null"})


BAD = [
    # (overrides, key named, words the message must contain)
    ({"net.thread_radius": -1}, "net.thread_radius", ["-1", "must be > 0", "(m)"]),
    ({"net.thread_radius": -0.001}, "net.thread_radius", ["-0.001", "must be > 0 (m)"]),
    ({"net.thread_radus": 1}, "net.thread_radus", ["not a known key", "thread_radius"]),
    ({"net.nodes_per_side": 1}, "net.nodes_per_side", ["1", ">= 2"]),
    ({"net.nodes_per_side": 7.5}, "net.nodes_per_side", ["7.5", "integer"]),
    ({"duration": "long"}, "duration", ["long", "must be a number"]),
    ({"duration": float("nan")}, "duration", ["nan", "finite"]),
    ({"solver.method": "euler"}, "solver.method", ["euler", "bdf-klu", "explicit"]),
    ({"launch.direction": [0, 0, 0]}, "launch.direction", ["[0.0, 0.0, 0.0]", "zero vector"]),
    ({"launch.direction": [1, 0]}, "launch.direction", ["list of 3 numbers"]),
    ({"launch.spread_angle_deg": 95}, "launch.spread_angle_deg", ["95", "[0.0, 89.9]", "deg"]),
    ({"output.nodes": "maybe"}, "output.nodes", ["maybe", "true or false"]),
    ({"duration.x": 1}, "duration", ["is a value, not a section", "duration.x"]),
    ({"nett.nodes_per_side": 7}, "nett", ["not a known key"]),
    ({"net.wind": {1, 2}}, "net.wind", ["must be a number, string"]),
    (["duration"], "--set", ["duration", "key.path=value"]),
    (["duration=[1, 2"], "duration", ["not a valid YAML value"]),
    ({"output.rate_hz": 1e10}, "output.rate_hz", ["1e+10", "1e7 output rows"]),
    ({"solver.method": "bullet", "net.drag_coefficient": 0.5}, "net.drag_model", ["Bullet"]),
    # a Python str is text, never silently a number (issue 13)
    ({"duration": "1e3"}, "duration", ["'1e3'", "quoted string", "must be a number"]),
    ({"net.nodes_per_side": "11"}, "net.nodes_per_side", ["'11'", "must be an integer"]),
    ({"seed": "3"}, "seed", ["'3'", "quoted"]),
    (["duration='0.5'"], "duration", ["'0.5'", "quoted"]),
]


@pytest.mark.parametrize("overrides,key,words", BAD, ids=[str(b[0]) for b in BAD])
def test_bad_input_raises_config_error_naming_the_key(overrides, key, words):
    with pytest.raises(ValueError) as e:
        netcatch.net_shot(small_config(ns=7, duration=0.01), overrides)
    err = e.value
    assert isinstance(err, netcatch.ConfigError)
    msg = str(err)
    assert err.key == key
    assert msg.startswith(key + ": ")
    assert msg == f"{err.key}: {err.value} {err.expected}"
    for w in words:
        assert w in msg, (w, msg)


def test_a_string_in_a_dict_config_is_not_a_number():
    with pytest.raises(netcatch.ConfigError, match=r"^duration: '0.5' \(a quoted string\)"):
        netcatch.net_shot({"duration": "0.5"})
    # words stay words, and "auto" stays auto
    r = netcatch.resolve_config(overrides={"solver.method": "adams", "net.first_natural_frequency": "auto"})
    assert r["solver"]["method"] == "adams" and r["net"]["first_natural_frequency"] == "auto"


def test_bad_dict_config():
    with pytest.raises(netcatch.ConfigError, match=r"^durration: 1 is not a known key"):
        netcatch.net_shot({"durration": 1})
    with pytest.raises(netcatch.ConfigError, match=r"^net: 3 must be a map of keys"):
        netcatch.net_shot({"net": 3})
    with pytest.raises(netcatch.ConfigError, match=r"^net: 3 is not a string key"):
        netcatch.net_shot({"net": {3: 1}})
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.net_shot(42)
    assert e.value.key == "config"


def test_missing_and_broken_scenario_files(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(netcatch.ConfigError, match="nope.yaml"):
        netcatch.net_shot(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("net: [1, 2\n")
    with pytest.raises(ValueError, match="broken.yaml"):
        netcatch.net_shot(broken)


def test_errors_are_the_clis(tmp_path):
    """The same bad --set gives the same message from the CLI (when the CLI is built)."""
    cli = os.environ.get("NETCATCH_CLI", "")
    if not cli or not os.path.exists(cli):
        pytest.skip("the netcatch CLI is not built in this tree")
    for override in ["net.thread_radius=-0.001", "net.thread_radus=1", "solver.method=euler",
                     "launch.direction=[0, 0, 0]", "duration"]:
        p = subprocess.run([cli, "net", "--set", override, "--out", str(tmp_path / "out")],
                           capture_output=True, text=True, timeout=60)
        assert p.returncode == 2, p.stderr
        with pytest.raises(netcatch.ConfigError) as e:
            netcatch.net_shot(overrides=[override])
        assert p.stderr.strip() == f"netcatch net: config error: {e.value}"
        assert not (tmp_path / "out").exists()
