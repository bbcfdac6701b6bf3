"""Sparse 2D primitives on synthetic edges and lines: position, orientation, phase, colours."""

from __future__ import annotations

import numpy as np
import pytest

from ega.vision_backends.stereo.extract import extract_primitives, winner_take_all
from ega.vision_backends.stereo.idim import intrinsic_dimensionality
from ega.vision_backends.stereo.monogenic import monogenic
from ega.vision_backends.stereo.params import ExtractParams

SIZE = 160
SS = 8
BLUE = np.array([0.1, 0.2, 0.8])
YELLOW = np.array([0.9, 0.8, 0.1])


def coloured_halves(normal_deg: float, offset: float = 0.3) -> np.ndarray:
    """RGB uint8 image: YELLOW where (u, v)·n > offset (n at normal_deg from +u towards +v,
    coordinates from the image centre), BLUE elsewhere; 8× supersampled."""
    v, u = (np.mgrid[0:SIZE * SS, 0:SIZE * SS] + 0.5) / SS - 0.5 - SIZE / 2
    a = np.radians(normal_deg)
    mask = (u * np.cos(a) + v * np.sin(a) > offset).astype(float)
    cover = mask.reshape(SIZE, SS, SIZE, SS).mean(axis=(1, 3))[..., None]
    img = cover * YELLOW + (1 - cover) * BLUE
    return np.round(img * 255).astype(np.uint8)


def primitives(img: np.ndarray):
    mono = monogenic(img)
    return extract_primitives(img, mono, intrinsic_dimensionality(mono, 8.0))


@pytest.mark.parametrize("normal_deg", [0.0, 30.0, 70.0, 100.0, 135.0, 200.0, 300.0])
def test_primitives_lie_on_the_edge(normal_deg: float) -> None:
    offset = 0.3
    prims = primitives(coloured_halves(normal_deg, offset))
    a = np.radians(normal_deg)
    n = np.array([np.cos(a), np.sin(a)])
    centred = prims.uv - SIZE / 2
    dist = centred @ n - offset
    inner = np.all(np.abs(prims.uv - SIZE / 2) < SIZE / 2 - 16, axis=1)
    assert inner.sum() >= 15
    assert np.abs(dist[inner]).max() < 1.0
    assert np.median(np.abs(dist[inner])) < 0.25
    # tangent ⟂ n, θ ∈ [0, π)
    assert np.all((prims.theta >= 0) & (prims.theta < np.pi))
    t = prims.tangent[inner]
    assert np.degrees(np.arcsin(np.abs(t @ n).max())) < 1.5
    # sparse: no two closer than 0.8 s
    d = np.linalg.norm(prims.uv[:, None] - prims.uv[None], axis=2) + np.eye(len(prims)) * 99
    assert d.min() >= 0.8 * 5.0 - 1.0
    # colours and phase follow n_left: YELLOW (brighter) lies on +n
    left_is_yellow = prims.left_normal[inner] @ n > 0
    cl, cr = prims.color_left[inner], prims.color_right[inner]
    want_l = np.where(left_is_yellow[:, None], YELLOW, BLUE)
    want_r = np.where(left_is_yellow[:, None], BLUE, YELLOW)
    assert np.abs(cl - want_l).max() < 0.03 and np.abs(cr - want_r).max() < 0.03
    assert np.all(prims.color_confidence[inner][:, [0, 2]] > 0.9)
    phase = prims.phase[inner]
    expected = np.where(left_is_yellow, np.pi / 2, -np.pi / 2)
    assert np.abs(np.angle(np.exp(1j * (phase - expected)))).max() < 0.35


def test_line_primitives_have_line_phase_and_middle_colour() -> None:
    img = np.zeros((SIZE, SIZE, 3), np.uint8)
    img[:] = (np.array([0.2, 0.2, 0.2]) * 255).astype(np.uint8)
    img[:, 80] = (np.array([0.9, 0.9, 0.9]) * 255).astype(np.uint8)  # bright 1-px line
    prims = primitives(img)
    inner = np.abs(prims.uv[:, 1] - SIZE / 2) < SIZE / 2 - 16
    assert inner.sum() >= 15
    assert np.abs(prims.uv[inner, 0] - 80.0).max() < 0.5
    assert np.abs(np.angle(np.exp(1j * prims.phase[inner]))).max() < 0.2  # bright line: 0
    assert np.all(prims.color_middle[inner] > 0.5)  # bilinear mix over the ±0.75 px strip
    assert np.abs(prims.color_left[inner] - 0.2).max() < 0.1


def test_winner_take_all_keeps_the_best_and_spaces_them() -> None:
    uv = np.array([[10, 10], [11, 10], [14, 10], [20, 10]])
    score = np.array([1.0, 2.0, 0.5, 0.1])
    keep = winner_take_all(uv, score, 4.0, (30, 30))
    assert keep.tolist() == [1, 3]  # 0 and 2 lie within 4 px of 1


def test_border_primitives_are_dropped() -> None:
    prims = primitives(coloured_halves(90.0))
    b = ExtractParams().border
    assert np.all((prims.uv >= b - 1) & (prims.uv <= SIZE - b))
