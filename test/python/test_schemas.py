"""Every command's schema from Python (issue 14, D5): describe() / defaults() / resolve_config() for
net, shoot, envelope_build, envelope_validate, pursuit (and vision when built), a scenario by name or
path, and a mistyped scenario name listing the shipped ones."""
import os
import subprocess
from pathlib import Path

import pytest

import netcatch

SCHEMAS = ["net", "shoot", "envelope_build", "envelope_validate", "pursuit"]
DATA = Path(__file__).resolve().parents[2] / "data" / "scenarios"


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


@pytest.mark.parametrize("schema", SCHEMAS + (["vision"] if hasattr(netcatch, "vision_defaults") else []))
def test_describe_defaults_and_resolve_agree(schema):
    rows = netcatch.describe(schema)
    flat = flatten(netcatch.defaults(schema))
    assert [r[0] for r in rows] == list(flat), schema  # the same keys, in schema order
    assert all(len(r) == 4 for r in rows)
    # The schema's default scenario resolves (read and checked, not run) to the same keys.
    assert list(flatten(netcatch.resolve_config(schema=schema))) == list(flat)


def test_schemas_differ_where_the_commands_do():
    assert "target.position" in flatten(netcatch.defaults("shoot"))
    assert "target.position" not in flatten(netcatch.defaults("net"))
    assert any(k.startswith("pursuers.") for k in flatten(netcatch.defaults("pursuit")))
    # describe() with no argument is the net schema, as before.
    assert netcatch.describe() == netcatch.describe("net")


def test_scenario_by_name_or_path_picks_its_command():
    by_name = netcatch.resolve_config("paper_field")
    by_path = netcatch.resolve_config(str(DATA / "paper_field.yaml"))
    assert by_name == by_path and "pursuers" in by_name and "output" in by_name
    assert "compare_estimators" in by_name["output"]  # a pursuit key, not rejected as a net key
    assert "capture" in netcatch.resolve_config("shoot_default")
    assert "validation" in netcatch.resolve_config("envelope_validate")
    # An explicit schema that does not fit names the key it does not know.
    with pytest.raises(netcatch.ConfigError):
        netcatch.resolve_config("paper_field", schema="net")


def test_mistyped_scenario_lists_the_shipped_ones():
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.resolve_config("paper_feild")
    assert e.value.key == "config" and "paper_field" in str(e.value) and "shoot_default" in str(e.value)
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.defaults("nett")
    assert e.value.key == "schema" and "envelope_validate" in str(e.value)


def test_cli_mistyped_scenario_lists_the_shipped_ones(tmp_path):
    cli = os.environ.get("NETCATCH_CLI")
    if not cli:
        pytest.skip("NETCATCH_CLI not set")
    out = tmp_path / "run"
    r = subprocess.run([cli, "run", "paper_feild", "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "scenario" in r.stderr and "paper_field" in r.stderr, r.stderr
    assert not out.exists()


def test_static_fire_test_warns_once_per_call():
    """Issue 14, D6: a scenario armed with fire.test = static (paper_field) raises one UserWarning
    naming fire.test in run, batch and PursuitSim; time_of_flight raises none."""
    import warnings

    short = {"duration": 0.2}
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        netcatch.run("paper_field", short, seed=1)
        netcatch.batch("paper_field", short, trials=2, jobs=1, seed=1)
        netcatch.PursuitSim("paper_field", short, seed=1, log=False)
    msgs = [str(x.message) for x in w if issubclass(x.category, UserWarning)]
    assert len(msgs) == 3 and all(m.startswith("fire.test = static") for m in msgs), msgs
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        netcatch.run("paper_field", dict(short, **{"fire.test": "time_of_flight"}), seed=1)
