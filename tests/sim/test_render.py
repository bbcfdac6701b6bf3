"""The stereo rig: exact OpenCV calibration, metric depth, geom segmentation, determinism."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from ega.sim import RigConfig, build_world, load_scene
from ega.specs import Capture


@pytest.fixture(scope="module")
def world():
    w = build_world(load_scene("default"))
    yield w
    w.close()


@pytest.fixture(scope="module")
def images(world):
    return world.render_stereo()


def test_rig_defaults_are_a_bumblebee2():
    cfg = RigConfig()
    assert (cfg.width, cfg.height, cfg.focal, cfg.baseline) == (640, 480, 540.0, 0.12)
    assert math.isclose(cfg.fovy, math.degrees(2 * math.atan(240 / 540)))
    calib = cfg.calibration()
    assert np.allclose(calib.R, np.eye(3), atol=1e-12)
    assert np.allclose(calib.T, [-0.12, 0.0, 0.0], atol=1e-12)
    assert np.allclose(calib.left.K, calib.right.K)
    T = calib.left.T_world_camera
    assert np.isclose(np.linalg.det(T[:3, :3]), 1.0)
    assert 0.9 < np.linalg.norm(T[:3, 3] - np.array([0.5, 0, 0])) < 1.1
    assert T[2, 1] < 0  # image y (down) points down in the world


def test_images_have_the_promised_types(images):
    assert images.left.shape == images.right.shape == (480, 640, 3)
    assert images.left.dtype == images.right.dtype == np.uint8
    assert images.depth.shape == (480, 640) and images.depth.dtype == np.float32
    assert images.segmentation.shape == (480, 640) and images.segmentation.dtype == np.int32
    assert not np.array_equal(images.left, images.right)


def test_calibration_projects_object_centres_onto_their_pixels(world, images):
    calib = world.rig.calibration
    for obj in world.objects:
        T = obj.pose()
        top = T[:3, 3] + T[:3, 2] * obj.definition.size[2] * 0.5
        (u, v), = calib.left.project(top[None])
        seg = images.segmentation[int(round(v)), int(round(u))]
        assert seg in obj.geom_ids, obj.name


def test_depth_is_metric_along_the_optical_axis(world, images):
    calib = world.rig.calibration
    box = next(o for o in world.objects if o.name == "box_medium")
    T = box.pose()
    top = T[:3, 3] + T[:3, 2] * box.definition.size[2]  # centre of the top face
    (u, v), = calib.left.project(top[None])
    p_cam = np.linalg.inv(calib.left.T_world_camera) @ np.r_[top, 1.0]
    assert images.depth[int(round(v)), int(round(u))] == pytest.approx(p_cam[2], abs=0.003)
    # the floor far from objects: depth = distance along the axis to the plane z = 0
    u, v = 20, 470
    ray = calib.left.rays(np.array([[u, v]]))[0]
    c = calib.left.position
    hit = c + ray * (-c[2] / ray[2])
    z = (np.linalg.inv(calib.left.T_world_camera) @ np.r_[hit, 1.0])[2]
    assert images.depth[v, u] == pytest.approx(z, rel=0.01)
    assert images.segmentation[v, u] == world.surface_geom_ids[0]


def test_right_view_matches_the_disparity(world, images):
    # the box's top centre in the right image is f*b/z to the left
    calib = world.rig.calibration
    can = next(o for o in world.objects if o.name == "can")
    T = can.pose()
    top = T[:3, 3] + T[:3, 2] * can.definition.size[2]
    (ul, vl), = calib.left.project(top[None])
    (ur, vr), = calib.right.project(top[None])
    assert vl == pytest.approx(vr, abs=1e-6)
    z = (np.linalg.inv(calib.left.T_world_camera) @ np.r_[top, 1.0])[2]
    assert ul - ur == pytest.approx(540 * 0.12 / z, rel=1e-6)
    red = images.right[int(round(vr)) + 2, int(round(ur))]
    assert red[0] > 120 and red[1] < 80  # the red can


def test_rendering_is_deterministic():
    a = build_world(load_scene("clutter:6", seed=4))
    b = build_world(load_scene("clutter:6", seed=4))
    ia, ib = a.render_stereo(), b.render_stereo()
    for name in ("left", "right", "depth", "segmentation"):
        assert np.array_equal(getattr(ia, name), getattr(ib, name)), name
    a.close()
    b.close()


def test_render_is_fast(world):
    world.render_stereo()
    t0 = time.perf_counter()
    for _ in range(3):
        world.render_stereo()
    per_pair = (time.perf_counter() - t0) / 3
    assert per_pair < 0.3  # target 0.15 s, see benchmarks/bench_world.py


def test_capture_fills_everything(world):
    cap = world.capture()
    assert isinstance(cap, Capture) and cap.world is world
    assert cap.left.shape == (480, 640, 3) and cap.depth is not None
    assert cap.segmentation is not None and cap.calibration.baseline == pytest.approx(0.12)


def test_world_renders_with_a_table():
    from dataclasses import replace

    from ega.sim import TableConfig

    scene = replace(load_scene("single:cup"), table=TableConfig())
    w = build_world(scene)
    assert w.settle_report.ok
    assert w.objects[0].pose()[2, 3] == pytest.approx(0.4, abs=0.002)
    img = w.render_stereo()
    assert len(w.surface_geom_ids) == 2
    assert np.isin(img.segmentation, w.objects[0].geom_ids).any()
    w.close()
