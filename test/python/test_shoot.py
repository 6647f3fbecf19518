"""netcatch.shoot: a net shot at a target from Python (same code as `netcatch shoot`).

On the drag-free shot (data/scenarios/shoot_drag_free.yaml, the default until 2026-12-25: a net whose
centre is ballistic, so a miss is proven early; these are tests of the binding, not of the default net):
a centred hit is captured (the drag-free launch's bunched centre passes (8, 0.02, -0.79) at ~0.40 s),
a target 3 m off the axis is missed and its net is the free flight of netcatch.net_shot (ended early
once the miss is proven, the whole of it with capture.stop_at_verdict false), a bad key or
mesh raises ConfigError naming it, the verdict equals the CLI's, and the GIL is released."""
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import netcatch

HIT = {"target.position": [8.0, 0.02, -0.79], "capture.stop_at_verdict": True}
SCENARIOS = Path(__file__).resolve().parents[2] / "data" / "scenarios"
SHOT = str(SCENARIOS / "shoot_drag_free.yaml")


def shoot_in_a_thread(**kw):
    """netcatch.shoot(**kw) on a worker thread while this thread counts: the result, the number of
    counts and the seconds it took (the GIL test's evidence)."""
    box = {}
    worker = threading.Thread(target=lambda: box.update(r=netcatch.shoot(SHOT, **kw)))
    n = 0
    start = time.perf_counter()
    worker.start()
    while worker.is_alive():
        n += 1
    return box["r"], n, time.perf_counter() - start


@pytest.fixture(scope="module")
def hit_in_a_thread():
    # One centred contact shot serves every test below (at the default contact.frequency 20000 a
    # contact shot costs ~3x one at 5000): it runs on a worker thread, so the GIL test reads it too.
    return shoot_in_a_thread(overrides=HIT)


@pytest.fixture(scope="module")
def hit(hit_in_a_thread):
    return hit_in_a_thread[0]


def test_centred_hit_is_captured(hit):
    v = hit["verdict"]
    assert v["outcome"] == "captured"
    assert v["contact_held"] and v["enclosure_depth"] >= 0
    # First contact when the net's front (20 m/s) reaches the target's back face.
    assert (8.0 - 0.16 - 0.3) / 20 < v["first_contact_time"] < (8.0 + 0.16) / 20
    assert hit["status"]["status"] == "complete" and "verdict" in hit["status"]["message"]
    T = hit["t"].shape[0]
    assert hit["corners"].shape == (T, 4, 3) and hit["nodes"].shape == (T, 365, 3)
    tg, c = hit["target"], hit["contacts"]
    assert tg["p"].shape == (T, 3) and tg["q"].shape == (T, 4) and tg["v"].shape == (T, 3) and tg["w"].shape == (T, 3)
    np.testing.assert_allclose(np.linalg.norm(tg["q"], axis=1), 1.0, atol=1e-12)
    np.testing.assert_array_equal(tg["p"], np.tile([8.0, 0.02, -0.79], (T, 1)))  # kinematic, hovering
    assert c["num_contacts"].dtype == np.int32 and c["force"].shape == (T, 3) and c["torque"].shape == (T, 3)
    # Contact starts at the first output time at or after first contact, and pushes the target along +x.
    k = int(np.argmax(c["num_contacts"] > 0))
    assert c["t"][k] >= v["first_contact_time"] - 1e-12 and c["t"][k] - v["first_contact_time"] < 1 / 200 + 1e-12
    assert np.all(c["num_contacts"][: k] == 0)
    assert c["force"][k:, 0].max() > 0
    assert hit["stats"]["contact"]["queries"] > 0
    # As stats.json: the deepest penetration, and the pierce count behind netcatch shoot's warning
    # (a pierce is a contact whose axis reached the surface: d >= R = 5.5 mm).
    c = hit["stats"]["contact"]
    assert 0 < c["max_penetration"] and c["pierced_queries"] >= 0
    assert 0 < c["first_contact_penetration"] <= c["max_penetration"]  # the first one seen is one of them
    assert c["pierced_queries"] == 0 or c["max_penetration"] >= 0.0055 - 1e-9


def test_far_miss_is_missed_and_net_flies_free():
    r = netcatch.shoot(SHOT, overrides={"target.position": [8.0, 3.0, -0.75]}, duration=0.5)
    assert r["verdict"]["outcome"] == "missed" and r["verdict"]["first_contact_time"] == -1
    assert np.all(r["contacts"]["num_contacts"] == 0)
    assert r["stats"]["contact"]["queries"] == 0
    free = netcatch.net_shot(str(SCENARIOS / "net_drag_free.yaml"), {"duration": 0.5, "output.rate_hz": 200})
    # The shot ends at its verdict (capture.stop_at_verdict): a miss once the net provably cannot
    # reach the target before `duration` (shoot.h); until then it is the free flight, bit for bit.
    n = len(r["corners"])
    assert 1 < n < len(free["corners"]) and "cannot reach" in r["verdict"]["note"]
    assert r["verdict"]["window_end"] == 0.5
    np.testing.assert_array_equal(r["corners"], free["corners"][:n])
    full = netcatch.shoot(SHOT, overrides={"target.position": [8.0, 3.0, -0.75], "capture.stop_at_verdict": False},
                          duration=0.5)
    np.testing.assert_array_equal(full["corners"], free["corners"])


def test_bad_key_and_mesh_raise_config_error():
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.shoot(SHOT, overrides={"target.positon": [1, 2, 3]})
    assert e.value.key == "target.positon"
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.shoot(SHOT, target__mesh="meshes/no_such.obj")
    assert e.value.key == "target.mesh" and "no_such" in str(e.value)
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.shoot(SHOT, overrides=["solver.method=bullet"])
    assert e.value.key == "solver.method"


def test_nodes_optional():
    r = netcatch.shoot(SHOT, overrides={"output.nodes": False, "target.position": [8.0, 3.0, 0.0]}, duration=0.05)
    assert "nodes" not in r and r["corners"].shape[0] == r["t"].shape[0]


def test_verdict_equals_cli(hit, tmp_path):
    cli = os.environ.get("NETCATCH_CLI")
    if not cli:
        pytest.skip("NETCATCH_CLI not set (the netcatch program is not built)")
    out = tmp_path / "shot"
    sets = ["--set", "target.position=[8.0, 0.02, -0.79]", "--set", "capture.stop_at_verdict=true"]
    p = subprocess.run([cli, "shoot", SHOT, *sets, "--out", str(out), "--quiet"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads((out / "verdict.json").read_text()) == hit["verdict"]


def test_gil_released_during_shoot(hit_in_a_thread):
    r, n, secs = hit_in_a_thread
    assert r["verdict"]["outcome"] == "captured"
    assert secs > 0.1, "the shot must be long enough to tell"
    assert n > 10000, "this thread must keep running while the shot runs"
