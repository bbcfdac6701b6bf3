"""Edges at a depth jump matched on their near side (``ega.vision_backends.stereo.occluding``).

A textured square floats in front of a textured background; the right view shifts each by its
own disparity, so the background beside the square's edges differs between the views while
the square's own texture does not.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter, map_coordinates

from ega.vision_backends.stereo.occluding import near_side_disparity
from ega.vision_backends.stereo.params import ReconParams

H, W = 120, 200
X0, X1 = 80, 140  # the square's columns in the left image
D_FG, D_BG = 23.4, 9.0  # disparities [px]


def _texture(seed: int) -> np.ndarray:
    noise = np.random.default_rng(seed).uniform(0, 255, (H, W + 80, 3))
    tex = gaussian_filter(noise, sigma=(1.5, 1.5, 0))
    return (tex - tex.mean()) * 3.0 + 128.0


def _pair() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    fg, bg = _texture(1), _texture(2)
    v, u = np.mgrid[0:H, 0:W].astype(float)

    def look(tex: np.ndarray, uu: np.ndarray) -> np.ndarray:
        return np.stack([map_coordinates(tex[..., c], [v, uu + 40], order=1)
                         for c in range(3)], axis=2)

    left = np.where(((u >= X0) & (u < X1))[..., None], look(fg, u), look(bg, u))
    ur = u + D_FG  # the left column each right pixel of the square comes from
    right = np.where(((ur >= X0) & (ur < X1))[..., None], look(fg, ur), look(bg, u + D_BG))
    disparity = np.where((u >= X0) & (u < X1), D_FG, D_BG).astype(np.float32)
    return (np.clip(left, 0, 255).astype(np.uint8), np.clip(right, 0, 255).astype(np.uint8),
            disparity)


@pytest.fixture(scope="module")
def pair() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return _pair()


def test_silhouettes_take_the_near_sides_disparity(pair) -> None:
    left, right, disparity = pair
    rows = np.arange(30.0, 91.0, 10.0)
    # both vertical edges of the square: the background is on the left of one, on the right of
    # the other; θ = π/2 (tangent down the image)
    uv = np.concatenate([np.column_stack([np.full(len(rows), X0 - 0.5), rows]),
                         np.column_stack([np.full(len(rows), X1 - 0.5), rows])])
    theta = np.full(len(uv), np.pi / 2)
    low, high = np.full(len(uv), D_BG), np.full(len(uv), D_FG)
    d, score, normal = near_side_disparity(left, right, uv, theta, disparity, low, high)
    # the right view resamples the texture at a fraction of a pixel, which costs some ZNCC
    assert np.median(score) >= ReconParams().near_side_min_score and np.all(score > 0.8)
    np.testing.assert_allclose(d, D_FG, atol=0.3)
    inward = np.where(uv[:, 0] < 0.5 * (X0 + X1), 1.0, -1.0)  # +u into the square on its left
    np.testing.assert_allclose(normal[:, 0], inward)


def test_a_window_over_the_background_disagrees(pair) -> None:
    """The same search with the near side taken to be the background (a disparity map that
    says so) does not find the square's disparity: the side is what makes it work."""
    left, right, disparity = pair
    uv = np.column_stack([np.full(5, X0 - 0.5), np.arange(40.0, 81.0, 10.0)])
    swapped = np.where(disparity == D_FG, 0.0, 50.0).astype(np.float32)
    d, _, normal = near_side_disparity(left, right, uv, np.full(5, np.pi / 2), swapped,
                                       np.full(5, D_BG), np.full(5, D_FG))
    assert np.all(normal[:, 0] < 0)
    assert np.all(np.abs(d - D_FG) > 1.0)


def test_empty_range_and_no_primitives(pair) -> None:
    left, right, disparity = pair
    d, score, _ = near_side_disparity(left, right, np.array([[X0 - 0.5, 50.0]]),
                                      np.array([np.pi / 2]), disparity, np.array([np.inf]),
                                      np.array([-np.inf]))
    assert np.isnan(d[0]) and score[0] == -1.0
    d, score, normal = near_side_disparity(left, right, np.zeros((0, 2)), np.zeros(0),
                                           disparity, np.zeros(0), np.zeros(0))
    assert d.shape == score.shape == (0,) and normal.shape == (0, 2)
