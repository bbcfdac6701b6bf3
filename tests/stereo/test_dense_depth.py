"""The stereo backend's dense depth (``PrimitiveSet.surface``, ``source="disparity"``): accuracy
and coverage against the simulator's rendered depth, the camera it refers to, bad input.

Simulated thresholds: the values measured on the default scene seen through the rx60_parallel
rig (1024 × 768, f = 864 px, B = 0.12 m, objects at 0.5–0.7 m; the dense stage matches at half
scale) with a margin of about 2× on the errors and the phantom fraction and about half the
measured coverage, so that a real regression (no texture mask: 78 % of the measured pixels
> 2 cm off; a wrong focal, baseline or scale: every depth off by that factor; a lost stage:
no surface) fails while rendering differences between machines do not.
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

from ega.camera import CameraModel, StereoCalibration
from ega.errors import EgaError, InputError
from ega.specs import Capture
from ega.timing import StageTimer
from ega.vision_backends.stereo.dense import dense_depth, disparity_range, matching_scale
from ega.vision_backends.stereo.params import DenseParams
from ega.vision_backends.stereo.pipeline import StereoBackend
from ega.vision_backends.stereo.rectify import make_rectification

from .synthetic import Polygon, render, rig, tilted_quad

PHANTOM = 0.02
"""A measured depth this far from the true one [m] counts as a phantom (or a hole)."""


# --- the simulated scene ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sim_run():
    """(capture, object-pixel mask, StereoResult, dense-stage seconds) of the default scene seen
    by the rx60_parallel rig."""
    sim = pytest.importorskip("ega.sim")
    pytest.importorskip("mujoco")
    from ega.embodiments.rx60_parallel.sim import RIG_FOCAL, RIG_LOOK_AT, RIG_POSITION, RIG_SIZE

    rig_config = sim.RigConfig(position=RIG_POSITION, look_at=RIG_LOOK_AT, width=RIG_SIZE[0],
                               height=RIG_SIZE[1], focal=RIG_FOCAL)
    try:
        # flat colours: this tests the texture-support mask on textureless faces and floor
        # (the grain's case is test_disparity.py)
        world = sim.build_world(replace(sim.load_scene("default"), rig=rig_config,
                                        look="flat"))
        capture = world.capture()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"cannot render the simulated scene: {exc}")
    objects = np.isin(capture.segmentation, sorted(world.object_geom_ids))
    world.close()
    timer = StageTimer()
    result = StereoBackend().run(capture, timer)
    return capture, objects, result, timer.seconds["dense"]


def _errors(capture: Capture, depth: np.ndarray) -> np.ndarray:
    both = np.isfinite(depth) & np.isfinite(capture.depth)
    return np.abs(depth - capture.depth)[both]


def test_surface_is_attached_in_the_left_camera(sim_run) -> None:
    capture, _, result, seconds = sim_run
    surface = result.primitives.surface
    assert surface is not None and surface.source == "disparity"
    assert surface.depth.shape == capture.depth.shape == (768, 1024)
    left = capture.calibration.left  # the simulator's pair is rectified: the identity path
    assert result.rectification.is_identity
    assert np.allclose(surface.camera.K, left.K)
    assert np.allclose(surface.camera.T_world_camera, left.T_world_camera)
    assert "dense" in result.seconds and result.dense is not None and result.dense.scale == 2
    assert seconds < 1.5  # measured 0.1–0.25 s on 2 shared cores (full scale: 1.1 s)


def test_depth_against_the_rendered_depth(sim_run) -> None:
    capture, objects, result, _ = sim_run
    depth = result.primitives.surface.depth
    err = _errors(capture, depth)
    assert len(err) > 25_000  # measured 53,400 px
    assert np.median(err) < 4.5e-3  # measured 2.1 mm
    on_objects = _errors(capture, np.where(objects, depth, np.nan))
    assert np.median(on_objects) < 4e-3  # measured 1.9 mm
    assert np.percentile(on_objects, 90) < 16e-3  # measured 8 mm
    # silhouettes: a band of an object's depth one to two pixels onto the floor
    assert np.mean(err > PHANTOM) < 0.25  # measured 0.12


def test_coverage_of_objects_and_texture(sim_run) -> None:
    """The objects' edges and the faces between them get a depth; the textureless floor does
    not (SGBM's fill there is the nearest object's disparity)."""
    capture, objects, result, _ = sim_run
    valid = result.primitives.surface.valid
    dense = result.dense
    s = dense.scale
    textured = np.zeros_like(valid)
    h, w = dense.textured.shape
    textured[:h * s, :w * s] = np.repeat(np.repeat(dense.textured, s, axis=0), s, axis=1)
    assert valid[textured].mean() > 0.6  # measured 0.98
    assert valid[objects].mean() > 0.4  # measured 0.84
    assert valid[~objects].mean() < 0.03  # measured 0.010
    assert 0.02 < valid.mean() < 0.15  # measured 0.068


def test_dense_stage_can_be_switched_off(sim_run) -> None:
    capture, _, _, _ = sim_run
    backend = StereoBackend().with_options({"dense.enabled": "false"})
    result = backend.run(capture)
    assert result.primitives.surface is None and result.dense is None
    assert "dense" not in result.seconds


# --- synthetic pairs (no renderer needed) -------------------------------------------------------

def _plane_distance(points: np.ndarray, poly: Polygon) -> np.ndarray:
    c = poly.corners
    n = np.cross(c[1] - c[0], c[3] - c[0])
    return np.abs((points - c[0]) @ (n / np.linalg.norm(n)))


@pytest.mark.parametrize("rectified", [True, False])
def test_surface_points_lie_on_the_quad(rectified: bool) -> None:
    """A tilted quad at 1 m: on the identity path the surface's camera is the left camera, else
    the rectified left camera; either way its points lie on the quad's plane."""
    if rectified:
        calib, quad = rig(), tilted_quad()
    else:
        T_wl = np.eye(4)
        T_wl[:3, :3] = cv2.Rodrigues(np.array([2.0, 0.3, 0.1]))[0]
        T_wl[:3, 3] = (0.3, -0.2, 1.1)
        calib = rig(T_wl, cv2.Rodrigues(np.radians([0.5, -3.0, 1.0]))[0],
                    np.array([-0.12, 0.004, 0.002]))
        q = tilted_quad()
        quad = Polygon(q.corners @ T_wl[:3, :3].T + T_wl[:3, 3], q.color)
    result = StereoBackend().run(Capture(render(calib.left, [quad]), render(calib.right, [quad]),
                                         calib))
    surface = result.primitives.surface
    rect = result.rectification
    assert rect.is_identity == rectified
    assert np.allclose(surface.camera.K, rect.K)
    assert np.allclose(surface.camera.T_world_camera, rect.T_world_rect)
    assert np.allclose(surface.camera.T_world_camera, calib.left.T_world_camera) == rectified
    points = surface.points()
    assert len(points) > 1000  # measured 2,500 (rectified) and 3,400 px
    d = _plane_distance(points, quad)
    assert np.median(d) < 3e-3 and np.percentile(d, 90) < 7e-3  # measured 1.3, 2.5 / 3.3 mm


def test_featureless_pair_has_no_depth() -> None:
    calib = rig()
    grey = np.full((480, 640, 3), 128, np.uint8)
    surface = StereoBackend().perceive(Capture(grey, grey.copy(), calib)).surface
    assert surface is not None and surface.coverage == 0.0


def test_disparity_range_and_scale() -> None:
    assert disparity_range(432.0, 0.12, (0.4, 2.0)) == (25, 112)  # the rx60 rig at half scale
    d_min, n = disparity_range(540.0, 0.12, (0.5, 1.0))
    assert d_min == 64 and n % 16 == 0 and d_min + n >= 130
    assert matching_scale(1024, 640) == 2 and matching_scale(640, 640) == 1
    assert matching_scale(2048, 640) == 4 and matching_scale(1024, 0) == 1


def test_too_small_images_give_an_empty_surface() -> None:
    """Narrower than the disparity range: OpenCV would refuse; the surface is just empty."""
    for width, height in ((4, 3), (16, 12)):
        K = np.array([[0.85 * width, 0, (width - 1) / 2], [0, 0.85 * width, (height - 1) / 2],
                      [0, 0, 1]])
        T_right = np.eye(4)
        T_right[0, 3] = 0.12
        calib = StereoCalibration(CameraModel(K, width, height, np.eye(4)),
                                  CameraModel(K, width, height, T_right))
        image = np.random.default_rng(0).integers(0, 255, (height, width, 3), dtype=np.uint8)
        dense = dense_depth(image, image, make_rectification(calib), DenseParams())
        assert dense.depth.shape == (height, width) and not np.isfinite(dense.depth).any()


# --- bad input: one-line errors -----------------------------------------------------------------

@pytest.fixture(scope="module")
def quad_pair():
    calib, quad = rig(), tilted_quad()
    return render(calib.left, [quad]), render(calib.right, [quad]), calib


def test_images_of_different_sizes(quad_pair) -> None:
    left, right, calib = quad_pair
    with pytest.raises(InputError, match="right: image size: expected 640x480 like the left"):
        StereoBackend().perceive(Capture(left, right[:400], calib))
    with pytest.raises(InputError, match="as in the calibration"):
        StereoBackend().perceive(Capture(left[:400], right[:400], calib))
    rect = make_rectification(calib)
    with pytest.raises(InputError, match="right: image size"):
        dense_depth(left, right[:, :600], rect, DenseParams())
    with pytest.raises(InputError, match="as in the calibration"):
        dense_depth(left[:400], right[:400], rect, DenseParams())


def test_broken_pairs(quad_pair) -> None:
    left, right, calib = quad_pair
    with pytest.raises(EgaError, match="no right image"):
        StereoBackend().perceive(Capture(left, None, calib))
    with pytest.raises(InputError, match="expected uint8"):
        StereoBackend().perceive(Capture(left, right.astype(np.float32), calib))
    with pytest.raises(InputError, match=r"expected an \(H, W, 3\) RGB image"):
        StereoBackend().perceive(Capture(left, right[:, :, :2], calib))
    # a right image of something else: no error, just little depth
    noise = np.random.default_rng(1).integers(0, 255, right.shape, dtype=np.uint8)
    surface = StereoBackend().perceive(Capture(left, noise, calib)).surface
    assert surface is not None and surface.coverage < 0.05


@pytest.mark.parametrize("key,value,message", [
    ("dense.block_size", "4", "dense.block_size: expected an odd number"),
    ("dense.z_range", "2, 1", "dense.z_range: expected 0 < near < far"),
    ("dense.mode", "7", "dense.mode: expected one of"),
])
def test_bad_dense_options(quad_pair, key: str, value: str, message: str) -> None:
    left, right, calib = quad_pair
    backend = StereoBackend().with_options({key: value})
    with pytest.raises(InputError, match=message):
        backend.perceive(Capture(left, right, calib))


def test_boolean_options() -> None:
    assert StereoBackend().with_options({"dense.enabled": "off"}).params.dense.enabled is False
    assert StereoBackend().with_options({"dense.pad_left": "true"}).params.dense.pad_left is True
    with pytest.raises(InputError, match="dense.enabled: expected bool, got 'maybe'"):
        StereoBackend().with_options({"dense.enabled": "maybe"})
    with pytest.raises(InputError, match="dense.channels: expected one of luminance, rgb"):
        StereoBackend().with_options({"dense.channels": "hsv"})


def test_grey_and_colour_matching_agree(sim_run) -> None:
    """SGBM on the grey pair (the default, a third faster) gives the depths of SGBM on the
    colour pair wherever both measure."""
    capture, _, result, _ = sim_run
    colour = StereoBackend().with_options({"dense.channels": "rgb"}).run(capture)
    grey = result.primitives.surface.depth
    both = np.isfinite(grey) & np.isfinite(colour.primitives.surface.depth)
    assert both.sum() > 0.8 * np.isfinite(grey).sum()
    diff = np.abs(grey - colour.primitives.surface.depth)[both]
    assert np.median(diff) < 1e-3 and np.mean(diff < 5e-3) > 0.95


def test_the_nearer_surface_wins_at_depth_edges() -> None:
    from ega.vision_backends.stereo.dense import nearest_within

    d = np.full((9, 9), 10.0, np.float32)  # the floor
    d[3:6, 3:6] = 20.0  # an object, nearer
    d[0, 0] = np.nan  # not measured
    out = nearest_within(d, 1)
    assert np.all(out[2:7, 2:7][1:-1, 1:-1] == 20.0)  # the object's own pixels
    assert out[2, 4] == 20.0 and out[4, 6] == 20.0  # a pixel around it takes its depth
    assert out[0, 4] == 10.0 and out[8, 8] == 10.0  # farther away the floor stays
    assert np.isnan(out[0, 0])  # what was not measured is not made up
    assert nearest_within(d, 0) is d
