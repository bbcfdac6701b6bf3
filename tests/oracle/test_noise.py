"""The noise model: off → exact and deterministic; on → seeded, bounded, mostly along the ray."""

from __future__ import annotations

import numpy as np

from ega.vision_backends.oracle import NoiseParams, OracleParams, make_backend
from ega.vision_backends.oracle.noise import position_sigmas


def _same(a, b) -> bool:
    return all(np.array_equal(getattr(a, n), getattr(b, n), equal_nan=True)
               for n in ("position", "direction", "color_left", "color_middle", "color_right",
                         "pixel")) and [c.tolist() for c in a.contours] == \
        [c.tolist() for c in b.contours]


def test_noise_off_is_deterministic(box_world, box_prims):
    again = make_backend().perceive(box_world[2])
    assert _same(box_prims, again)


def test_noise_is_seeded_bounded_and_mostly_along_the_ray(box_world, box_prims):
    cap = box_world[2]
    noise = NoiseParams(seed=7, depth_sigma=0.004, lateral_sigma=0.0005, direction_sigma_deg=3.0)
    backend = make_backend(OracleParams(noise=noise))
    a, b = backend.perceive(cap), backend.perceive(cap)
    assert _same(a, b)
    other = backend.with_seed(8).perceive(cap)
    assert not np.array_equal(other.position, a.position)
    # same primitives (noise is applied after visibility), moved
    assert [c.tolist() for c in a.contours] == [c.tolist() for c in box_prims.contours]
    exact = box_prims.position
    delta = a.position - exact
    C = cap.calibration.left
    ray = exact - C.position
    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
    along = np.einsum("ij,ij->i", delta, ray)
    across = np.linalg.norm(delta - along[:, None] * ray, axis=1)
    s_ray, s_lat = position_sigmas(exact, C.position, C.optical_axis, noise)
    assert np.all(np.abs(along) <= noise.truncation * s_ray + 1e-12)
    assert np.all(across <= noise.truncation * np.sqrt(2) * s_lat + 1e-12)
    assert np.std(along) > 3 * np.std(across)
    assert np.std(along) > 0.3 * s_ray.mean()  # really noisy, not a no-op
    tilt = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a.direction,
                                                  box_prims.direction), -1, 1)))
    assert tilt.max() <= noise.truncation * noise.direction_sigma_deg + 1e-9
    assert tilt.mean() > 0.5
    np.testing.assert_allclose(a.pixel, C.project(a.position), atol=1e-6)


def test_sigmas_grow_with_distance_and_eccentricity():
    p = NoiseParams(depth_sigma=0.002, lateral_sigma=0.001, reference_distance=1.0,
                    eccentricity_gain=1.0)
    C, axis = np.zeros(3), np.array([0.0, 0.0, 1.0])
    X = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [1.0, 0.0, 1.0]])
    s_ray, s_lat = position_sigmas(X, C, axis, p)
    np.testing.assert_allclose(s_ray[:2], [0.002, 0.008])  # ∝ z²
    np.testing.assert_allclose(s_lat[:2], [0.001, 0.002])  # ∝ z
    np.testing.assert_allclose(s_ray[2], 0.002 * (1 + np.pi / 4))  # 45° off axis, z = 1
