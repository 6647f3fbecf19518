"""netcatch.net_shot: shapes, output times, mass bookkeeping, ballistic centre of mass without drag,
determinism, config round trip and run status."""
import math

import numpy as np
import pytest

import netcatch
from conftest import launch_velocities, small_config


def test_module_metadata():
    assert isinstance(netcatch.__version__, str)
    assert netcatch.__version__.count(".") == 2
    assert issubclass(netcatch.ConfigError, ValueError)
    assert "net_shot" in netcatch.__doc__
    assert "overrides" in netcatch.net_shot.__doc__


def test_shapes_and_dtypes(small_shot):
    cfg, r = small_shot
    ns = cfg["net"]["nodes_per_side"]
    n = ns * ns + 4
    m = 2 * ns * (ns - 1) + 4
    t = r["t"]
    assert t.dtype == np.float64 and t.ndim == 1
    T = t.shape[0]
    assert T == round(cfg["duration"] * cfg["output"]["rate_hz"]) + 1
    assert r["nodes"].shape == (T, n, 3) and r["nodes"].dtype == np.float64
    assert r["corners"].shape == (T, 4, 3) and r["corners"].dtype == np.float64
    assert r["masses"].shape == (n,) and r["masses"].dtype == np.float64
    assert r["threads"].shape == (m, 2) and r["threads"].dtype == np.int32
    assert r["corner_nodes"].shape == (4,)
    assert r["nodes"].flags.c_contiguous and r["corners"].flags.c_contiguous
    assert np.all(np.isfinite(r["nodes"]))
    assert isinstance(r["wall_seconds"], float) and r["wall_seconds"] >= 0
    assert isinstance(r["config_yaml"], str)


def test_output_times(small_shot):
    cfg, r = small_shot
    t = r["t"]
    assert t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 1.0 / cfg["output"]["rate_hz"], rtol=1e-9)
    assert t[-1] == pytest.approx(cfg["duration"], abs=1e-12)


def test_output_times_end_at_duration_off_grid():
    r = netcatch.net_shot(small_config(ns=7, duration=0.0125, output={"rate_hz": 1000}))
    t = r["t"]
    assert t.shape == (14,)  # 0, 1, ..., 12 ms and then 12.5 ms
    assert t[-1] == pytest.approx(0.0125, abs=1e-15)
    assert t[-2] == pytest.approx(0.012, abs=1e-15)


def test_corners_are_the_corner_nodes(small_shot):
    cfg, r = small_shot
    ns = cfg["net"]["nodes_per_side"]
    cn = r["corner_nodes"]
    assert list(cn) == [ns * ns + c for c in range(4)]
    assert np.array_equal(r["corners"], r["nodes"][:, cn, :])
    # The corners are a separate array, not a view into nodes.
    assert not np.shares_memory(r["corners"], r["nodes"])


def test_threads_topology(small_shot):
    cfg, r = small_shot
    ns = cfg["net"]["nodes_per_side"]
    th = r["threads"]
    n = ns * ns + 4
    assert th.min() >= 0 and th.max() < n
    grid = th[:-4]
    assert np.all(grid < ns * ns)
    # Grid threads join 4-neighbours: knot (a, b) = a*Ns + b.
    a, b = np.divmod(grid, ns)
    assert np.all(np.abs(a[:, 0] - a[:, 1]) + np.abs(b[:, 0] - b[:, 1]) == 1)
    # Each unordered grid pair appears once.
    assert len({tuple(sorted(p)) for p in grid.tolist()}) == grid.shape[0]
    # The last 4 threads end at the corner masses, tied to the grid corners, going round the net.
    assert list(th[-4:, 1]) == list(r["corner_nodes"])
    assert list(th[-4:, 0]) == [0, ns - 1, ns * ns - 1, (ns - 1) * ns]


def test_masses_match_the_parameters(small_shot):
    cfg, r = small_shot
    p = netcatch.resolve_config(cfg)["net"]
    ns = p["nodes_per_side"]
    area = math.pi * p["thread_radius"] ** 2
    l0 = p["side_length"] / (ns - 1)
    thread = p["thread_density"] * area
    grid_threads = 2 * ns * (ns - 1)
    expected = (thread * (grid_threads * l0 + 4 * p["corner_thread_length"])
                + ns * ns * p["knot_density"] * area * p["knot_length"]
                + 4 * p["corner_mass"])
    masses = r["masses"]
    assert np.all(masses > 0)
    assert masses.sum() == pytest.approx(expected, rel=1e-12)
    # Eq. (1) node by node: half of each adjacent thread's mass goes to each end.
    cn = r["corner_nodes"]
    np.testing.assert_allclose(masses[cn], p["corner_mass"] + 0.5 * thread * p["corner_thread_length"], rtol=1e-12)
    interior = ns + 1  # knot (1, 1): 4 grid threads
    assert masses[interior] == pytest.approx(
        p["knot_density"] * area * p["knot_length"] + 4 * 0.5 * thread * l0, rel=1e-12)


def ballistic_config(scheme):
    return small_config(
        ns=7, duration=0.05,
        net={"drag_model": "none"},
        solver={"explicit_scheme": scheme},
        gravity=[0.5, -0.25, -9.81],
        launch={"direction": [1, 0.5, 1], "muzzle_position": [1, 2, 3],
                "shooter_velocity": [0.3, -1.0, 0.2], "spread_angle_deg": 30},
    )


@pytest.mark.parametrize("scheme", ["rk4", "symplectic-euler"])
def test_centre_of_mass_is_ballistic_without_drag(scheme):
    """Internal thread forces cancel in pairs: with no drag the mass-weighted centre of mass follows
    x0 + v0 t + g t^2 / 2 exactly (RK4 integrates a quadratic exactly; symplectic Euler adds its
    known first-order term g h t / 2), v0 being the launch's analytic initial momentum / mass."""
    cfg = ballistic_config(scheme)
    r = netcatch.net_shot(cfg)
    assert r["status"]["status"] == "complete"
    m = r["masses"]
    M = m.sum()
    com = np.einsum("n,tnd->td", m, r["nodes"]) / M
    v0 = m @ launch_velocities(r, cfg) / M
    g = np.asarray(cfg["gravity"])
    t = r["t"][:, None]
    expected = com[0] + v0 * t + 0.5 * g * t**2
    if scheme == "symplectic-euler":
        h = r["stats"]["fixed_step"]
        assert 0 < h < 1e-3
        expected = expected + 0.5 * g * h * t
    err = np.linalg.norm(com - expected, axis=1)
    scale = np.linalg.norm(expected, axis=1)
    assert err.max() <= 1e-9 * scale.max(), err.max()
    # The net really does move apart (the test is not trivially about rigid motion).
    spread = np.linalg.norm(r["corners"][-1, 0] - r["corners"][-1, 2])
    assert spread > 2 * np.linalg.norm(r["corners"][0, 0] - r["corners"][0, 2])


def test_same_inputs_give_identical_results():
    cfg = small_config(ns=7, duration=0.03)
    a = netcatch.net_shot(cfg)
    b = netcatch.net_shot(cfg)
    for key in ("t", "nodes", "corners", "masses", "threads"):
        assert np.array_equal(a[key], b[key]), key
    assert a["stats"] == b["stats"] and a["status"] == b["status"]
    assert a["config_yaml"] == b["config_yaml"]


def test_cvode_method_runs_and_agrees_with_explicit():
    cfg = small_config(ns=7, duration=0.02)
    ex = netcatch.net_shot(cfg, {"solver.explicit_scheme": "rk4"})
    bdf = netcatch.net_shot(cfg, {"solver.method": "bdf-klu", "solver.rtol": 1e-8, "solver.atol": 1e-10})
    assert bdf["status"]["status"] == "complete"
    assert bdf["stats"]["method"] == "bdf-klu" and bdf["stats"]["steps"] > 0
    assert bdf["nodes"].shape == ex["nodes"].shape
    assert np.abs(bdf["corners"] - ex["corners"]).max() < 1e-4


def test_config_yaml_round_trip(tmp_path):
    cfg = small_config(ns=7, duration=0.02, launch={"direction": [1, 0, 1]})
    a = netcatch.net_shot(cfg)
    path = tmp_path / "resolved.yaml"
    path.write_text(a["config_yaml"])
    b = netcatch.net_shot(path)  # os.PathLike
    c = netcatch.net_shot(str(path))
    assert b["config_yaml"] == a["config_yaml"] == c["config_yaml"]
    assert np.array_equal(a["nodes"], b["nodes"]) and np.array_equal(a["nodes"], c["nodes"])
    assert "nodes_per_side: 7" in a["config_yaml"]


def test_default_scenario_with_overrides():
    r = netcatch.net_shot(overrides={"net.nodes_per_side": 7, "duration": 0.01, "solver.method": "explicit"})
    assert r["status"]["status"] == "complete"
    assert r["nodes"].shape == (11, 53, 3)
    # The default scenario launches along +x at 20 m/s: the knots' centroid moved ~0.2 m in x.
    knots = r["nodes"][:, :49]
    assert knots[-1, :, 0].mean() - knots[0, :, 0].mean() == pytest.approx(0.2, rel=0.05)


def test_stats_and_status_dicts(small_shot):
    _, r = small_shot
    s = r["stats"]
    assert s["method"] == "explicit-symplectic-euler"
    assert s["steps"] >= r["t"].shape[0] - 1 and s["rhs_evals"] >= s["steps"]
    assert s["fixed_step"] > 0
    st = r["status"]
    assert st == {"status": "complete", "solver_flag": 0, "message": "", "t_reached": pytest.approx(0.05)}


def test_timeout_keeps_the_partial_trajectory():
    r = netcatch.net_shot(small_config(ns=7, duration=0.1, solver={"timeout": 1e-9}))
    st = r["status"]
    assert st["status"] == "timeout" and "solver.timeout" in st["message"]
    T = r["t"].shape[0]
    assert 1 <= T < 101
    assert r["nodes"].shape[0] == T and r["corners"].shape[0] == T
    assert r["t"][-1] == pytest.approx(st["t_reached"])


def test_arrays_outlive_the_result_dict():
    r = netcatch.net_shot(small_config(ns=7, duration=0.01))
    nodes = r["nodes"]
    expected = nodes.copy()
    del r
    import gc
    gc.collect()
    assert np.array_equal(nodes, expected)
    nodes[0, 0, 0] = 42.0  # writeable, owned through its base capsule
    assert nodes.base is not None
