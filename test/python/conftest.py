"""Shared helpers for the pytest suite of the `netcatch` module.

Runs stay short: a 7-10 knots-per-side net, <= 0.1 s of flight, the explicit method where speed
matters (the CVODE methods on the default 19 x 19 net take far longer).
"""
import math

import numpy as np
import pytest

import netcatch


def small_config(ns=8, duration=0.05, method="explicit", **sections):
    """A nested config dict for a quick shot; extra sections are merged key by key."""
    cfg = {
        "net": {"nodes_per_side": ns},
        "duration": duration,
        "solver": {"method": method},
        "output": {"rate_hz": 1000},
    }
    for name, value in sections.items():
        if isinstance(value, dict):
            cfg.setdefault(name, {}).update(value)
        else:
            cfg[name] = value
    return cfg


def launch_velocities(result, cfg):
    """Initial node velocities (N, 3) of the folded launch, from the launch parameters alone.

    Knots move at speed * axis; corner mass c at corner_speed * (cos(spread) axis + sin(spread)
    radial_c), radial_c pointing from the muzzle to the corner's initial position (the corners
    start on that ray); every node adds the shooter velocity.
    """
    d = netcatch.resolve_config(cfg)
    launch = d["launch"]
    axis = np.asarray(launch["direction"], float)
    axis /= np.linalg.norm(axis)
    muzzle = np.asarray(launch["muzzle_position"], float)
    shooter = np.asarray(launch["shooter_velocity"], float)
    spread = math.radians(launch["spread_angle_deg"])
    n = result["masses"].shape[0]
    v = np.tile(launch["speed"] * axis + shooter, (n, 1))
    for c in result["corner_nodes"]:
        radial = result["nodes"][0, c] - muzzle
        radial /= np.linalg.norm(radial)
        v[c] = launch["corner_speed"] * (math.cos(spread) * axis + math.sin(spread) * radial) + shooter
    return v


@pytest.fixture(scope="session")
def small_shot():
    """One quick explicit shot, shared by the read-only property tests."""
    cfg = small_config(ns=8, duration=0.05)
    return cfg, netcatch.net_shot(cfg)
