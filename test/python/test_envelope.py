"""The envelope table from Python: queries agree with the C++ benchmarks' semantics, the
interpolated track has the table's shape, and bad input raises ConfigError naming the key."""
import numpy as np
import pytest

import netcatch


def test_table_queries():
    t = netcatch.EnvelopeTable()
    assert t.num_nodes == 135  # 5 x 3 x 3 shooter velocities x 3 winds (the default net flies in air, 2026-12-25)
    assert len(t.hash) == 16
    tr = t.track(shooter_vx=1.0)
    assert tr.shape == (len(t.times), 4, 3)
    # The net flies along +x_S: the corners' centroid advances.
    c = tr.mean(axis=1)
    assert c[-1, 0] > c[10, 0] > 0
    # A target on the net's path at mid flight is capturable by the time-of-flight test with the
    # corner quadrilateral; far to the side it is not.
    mid = c[40]
    assert t.time_of_flight(mid, np.zeros(3), capture_fraction=1.0) > 0
    assert t.time_of_flight(mid + np.array([0.0, 5.0, 0.0]), np.zeros(3)) < 0
    assert t.static(mid + np.array([0.0, 5.0, 0.0])) is False


def test_missing_table_is_a_config_error():
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.EnvelopeTable("/nonexistent/table.json")
    assert "envelope.table" in str(e.value)


def test_bad_validation_key():
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.envelope_validate(overrides={"validation.draws": 0})
    assert "validation.draws" in str(e.value)


def test_validate_reports_skill_no_skill_rules_and_the_truth_floor():
    s = netcatch.envelope_validate(overrides={"validation.draws": 3, "validation.bootstrap": 100})
    tof = s["variants"]["tof"]
    for k in ("n", "accuracy", "false_fire_rate", "missed_opportunity_rate", "confusion"):  # today's keys
        assert k in tof
    for k in ("precision", "recall", "f1", "mcc", "balanced_accuracy", "mcc_ci", "recall_ci"):
        assert k in tof["skill"]
    assert s["no_skill"]["never"]["fire_rate"] == 0.0
    assert s["no_skill"]["always"]["fire_rate"] == 1.0
    assert s["truth_floor"]["n"] == 3
