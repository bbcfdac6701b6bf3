"""3D primitives: exact plane intersection, and a rendered stereo pair of a known quad."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from ega.specs import Capture
from ega.vision_backends.stereo.pipeline import StereoBackend
from ega.vision_backends.stereo.reconstruct import intersect

from .synthetic import Polygon, edge_errors, render, rig, tilted_quad


def _projection(calib):
    K = calib.left.K
    P1 = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
    P2 = calib.right.K @ np.hstack([calib.R, calib.T.reshape(3, 1)])
    return P1, P2


def test_plane_intersection_is_exact_under_the_aperture_problem() -> None:
    rng = np.random.default_rng(0)
    calib = rig()
    P1, P2 = _projection(calib)
    n = 200
    X = np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.2, 0.2, n),
                         rng.uniform(0.6, 1.5, n)])
    T = rng.normal(size=(n, 3))
    T /= np.linalg.norm(T, axis=1, keepdims=True)

    def image(P, pts):
        h = np.column_stack([pts, np.ones(len(pts))]) @ P.T
        return h[:, :2] / h[:, 2:]

    uv_l, uv_l2 = image(P1, X), image(P1, X + 1e-3 * T)
    uv_r, uv_r2 = image(P2, X), image(P2, X + 1e-3 * T)
    d_l, d_r = uv_l2 - uv_l, uv_r2 - uv_r
    th_l, th_r = np.arctan2(d_l[:, 1], d_l[:, 0]), np.arctan2(d_r[:, 1], d_r[:, 0])
    shift = 3.0 * d_r / np.linalg.norm(d_r, axis=1, keepdims=True)  # 3 px along the right line
    Xr, Tr, sin_angle, _ = intersect(P1, P2, uv_l, th_l, uv_r + shift, th_r)
    ok = sin_angle > np.sin(np.radians(0.5))
    assert ok.sum() > 150
    assert np.abs(Xr[ok] - X[ok]).max() < 1e-6
    cos = np.einsum("ij,ij->i", Tr[ok], T[ok])
    assert cos.min() > 1 - 1e-9  # same sign: Θ projects along d_L


@pytest.fixture(scope="module")
def quad_run():
    calib = rig()
    quad = tilted_quad()
    left, right = render(calib.left, [quad]), render(calib.right, [quad])
    return calib, quad, StereoBackend().run(Capture(left, right, calib))


def _away_from_corners(prims, calib, quad, px: float = 8.0) -> np.ndarray:
    corners = calib.left.project(quad.corners)
    d = np.linalg.norm(prims.pixel[:, None, :] - corners[None], axis=2).min(axis=1)
    return d > px


def test_known_quad_is_reconstructed_within_millimetres(quad_run) -> None:
    calib, quad, res = quad_run
    prims = res.primitives
    assert len(prims) >= 60
    dist, angle = edge_errors(prims.position, prims.direction, [quad])
    far = _away_from_corners(prims, calib, quad)
    assert far.sum() >= 50
    assert np.median(dist[far]) < 1.5e-3 and np.percentile(dist[far], 90) < 3e-3
    # the worst primitive is 5 px from a corner: measured 8.2 mm off with the luminance filter,
    # 11.5 mm with the colour channels (filter.channels = rgb, the default)
    assert dist[far].max() < 10e-3 and dist.max() < 15e-3
    assert np.median(angle[far]) < 1.0 and np.percentile(angle[far], 90) < 5.0


def test_quad_edges_become_four_contours(quad_run) -> None:
    _, _, res = quad_run
    lengths = sorted(len(c) for c in res.primitives.contours)
    assert len(lengths) == 4 and lengths[0] >= 10


def test_covariance_is_positive_and_elongated_in_depth(quad_run) -> None:
    calib, _, res = quad_run
    cov = res.position_cov
    w, v = np.linalg.eigh(cov)
    assert np.all(w > -1e-12)
    ray = res.primitives.position - calib.left.position
    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
    along = np.abs(np.einsum("ij,ij->i", v[:, :, -1], ray))
    assert np.median(along) > 0.9
    assert np.all(np.sqrt(w[:, -1]) < 0.05)  # σ_x⊥ = 0.4 px gives about 1–2 cm at 1 m


def test_edges_near_the_epipolar_direction_are_not_matched(quad_run) -> None:
    _, _, res = quad_run
    theta = res.left.theta[res.reconstructed.source[:, 0]]
    assert np.all(np.abs(np.sin(theta)) >= np.sin(np.radians(12.0)) - 1e-9)


def test_unrectified_rig_in_a_world_frame() -> None:
    R_lr = cv2.Rodrigues(np.radians([0.5, -3.0, 1.0]))[0]
    T_wl = np.eye(4)
    T_wl[:3, :3] = cv2.Rodrigues(np.array([2.0, 0.3, 0.1]))[0]
    T_wl[:3, 3] = (0.3, -0.2, 1.1)
    calib = rig(T_wl, R_lr, np.array([-0.12, 0.004, 0.002]))
    q = tilted_quad()
    quad = Polygon(q.corners @ T_wl[:3, :3].T + T_wl[:3, 3], q.color)
    res = StereoBackend().run(Capture(render(calib.left, [quad]), render(calib.right, [quad]),
                                      calib))
    assert not res.rectification.is_identity
    prims = res.primitives
    assert len(prims) >= 60
    assert np.allclose(prims.camera_position, T_wl[:3, 3])
    dist, angle = edge_errors(prims.position, prims.direction, [quad])
    assert np.median(dist) < 2e-3 and np.percentile(dist, 90) < 5e-3
    assert np.median(angle) < 1.5
    # pixel: the source in the original left image
    assert np.abs(prims.pixel - calib.left.project(prims.position)).max() < 1e-6


def test_runtime_of_a_vga_pair(quad_run) -> None:
    _, _, res = quad_run
    assert set(res.seconds) >= {"rectify", "filter", "idim", "primitives2d", "match",
                                "reconstruct", "contours"}
    assert sum(res.seconds.values()) < 3.0


@pytest.mark.parametrize("rectified", [True, False])
def test_featureless_and_noise_images_give_no_primitives(rectified: bool) -> None:
    calib = rig() if rectified else rig(None, cv2.Rodrigues(np.radians([0.5, -3.0, 1.0]))[0],
                                        np.array([-0.12, 0.004, 0.002]))
    flat = np.full((480, 640, 3), 100, np.uint8)
    assert len(StereoBackend().perceive(Capture(flat, flat.copy(), calib))) == 0
    rng = np.random.default_rng(0)
    noise = [rng.integers(0, 255, (480, 640, 3), dtype=np.uint8) for _ in range(2)]
    prims = StereoBackend().perceive(Capture(noise[0], noise[1], calib))
    assert len(prims) < 5  # the noise threshold keeps white noise from becoming edges
