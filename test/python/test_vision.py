"""netcatch.render_view / Renderer / detect: a rendered view as a numpy image with its truth boxes,
and the detector on numpy images (skipped when the module was built without render/)."""
import numpy as np
import pytest

import netcatch

pytestmark = pytest.mark.skipif(not hasattr(netcatch, "render_view"), reason="built without render/")

SMALL = {"camera": {"width": 320, "height": 240, "hfov_deg": 40}}


def look(el_deg, rng=12.0, az_deg=40.0):
    cam = np.array([0.0, 0.0, 20.0])
    e, a = np.radians(el_deg), np.radians(az_deg)
    los = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    return cam, cam + rng * los


def test_render_view_image_and_truth():
    cam, target = look(15)
    img, truth, camera = netcatch.render_view(target, camera_position=cam, config=SMALL)
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    t = truth[0]
    assert t["object"] == "target" and t["visible"] and t["in_front"]
    b = t["box"]
    # Aimed at the target: its box is around the principal point.
    assert b["x0"] < 159.5 < b["x1"] and b["y0"] < 119.5 < b["y1"]
    # The drawn pixels inside the box differ from the sky around it.
    inside = img[int(b["y0"]) + 1:int(b["y1"]), int(b["x0"]) + 1:int(b["x1"])].astype(float)
    assert abs(inside.mean() - img[:20].astype(float).mean()) > 30
    K = np.asarray(camera["K"])
    assert K[0, 0] == pytest.approx(160 / np.tan(np.radians(20)))
    R = np.asarray(camera["R_WC"])
    np.testing.assert_allclose(R[:, 2], (target - cam) / np.linalg.norm(target - cam), atol=1e-12)


def test_renders_are_deterministic_and_cached_renderer_matches():
    cam, target = look(-30)
    a, ta, _ = netcatch.render_view(target, camera_position=cam, config=SMALL)
    b, tb, _ = netcatch.render_view(target, camera_position=cam, config=SMALL)
    r = netcatch.Renderer(SMALL)
    c, tc, _ = r.render(target, camera_position=cam)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    assert ta == tb == tc


def test_detect_finds_the_rendered_target_and_roi():
    for el in (15, -30):
        cam, target = look(el)
        pursuer = target + np.array([0.0, 0.0, 2.5])
        img, truth, _ = netcatch.render_view(target, pursuers=[pursuer], camera_position=cam, config=SMALL)
        boxes = netcatch.detect(img, config=SMALL)
        tb = truth[0]["box"]
        hits = [d for d in boxes if tb["x0"] - 1 <= 0.5 * (d["x0"] + d["x1"]) <= tb["x1"] + 1
                and tb["y0"] - 1 <= 0.5 * (d["y0"] + d["y1"]) <= tb["y1"] + 1]
        assert len(hits) == 1, (el, boxes, tb)
        # A region of interest away from everything finds nothing.
        assert netcatch.detect(img, config=SMALL, roi=(0, 200, 60, 40)) == []


def test_bad_inputs_raise_config_error():
    cam, target = look(15)
    with pytest.raises(netcatch.ConfigError, match="camera.width"):
        netcatch.render_view(target, camera_position=cam, config={"camera": {"width": 2}})
    with pytest.raises(netcatch.ConfigError, match="image"):
        netcatch.detect(np.zeros((10, 10), np.uint8))
    with pytest.raises(netcatch.ConfigError, match="camera_rotation"):
        netcatch.render_view(target, camera_position=cam, camera_rotation=np.eye(3) * 2, config=SMALL)
    assert "detector" in netcatch.vision_defaults()
    assert any(k == "detector.threshold" for k, *_ in netcatch.vision_describe())


def test_run_with_vision_bearings():
    """netcatch.run with sensing.model=vision (the vision sensor is registered at module init):
    rendered, detected bearings reach the estimators; bad vision keys raise ConfigError naming them."""
    r = netcatch.run("paper_field", {"sensing.model": "vision", "duration": 3.0, "pursuers.count": 2})
    inputs = r["tables"]["inputs"]
    valid = inputs["valid"] == 1
    assert valid.sum() > 10
    with pytest.raises(netcatch.ConfigError) as e:
        netcatch.run("paper_field", {"sensing.model": "vision", "sensing.vision.camera.width": 4})
    assert e.value.key == "sensing.vision.camera.width"
