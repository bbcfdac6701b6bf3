"""The monogenic filter on synthetic images: phase and orientation conventions (notes §2.1)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft as sfft

from ega.vision_backends.stereo.idim import intrinsic_dimensionality
from ega.vision_backends.stereo.monogenic import log_gabor, monogenic


def rotated_step(angle_deg: float, size: int = 96, offset: float = 0.0) -> np.ndarray:
    """Dark (40) → bright (200) step whose normal (dark → bright) points at angle_deg, measured
    from +u towards +v (clockwise on screen); antialiased by 8× supersampling."""
    ss = 8
    v, u = (np.mgrid[0:size * ss, 0:size * ss] + 0.5) / ss - 0.5 - size / 2
    a = np.radians(angle_deg)
    big = np.where(u * np.cos(a) + v * np.sin(a) > offset, 200.0, 40.0)
    return big.reshape(size, ss, size, ss).mean(axis=(1, 3))


def interpolated_phase_at_step(mono, r: int, c: int) -> float:
    """Phase where the even response crosses zero between columns c and c + 1."""
    e0, e1 = mono.even[r, c], mono.even[r, c + 1]
    o0, o1 = mono.h1[r, c], mono.h1[r, c + 1]
    w = e0 / (e0 - e1)
    return float(np.arctan2((1 - w) * o0 + w * o1, 0.0))


@pytest.mark.parametrize("bright_right", [True, False])
def test_step_edge_phase_is_plus_minus_half_pi(bright_right: bool) -> None:
    img = np.full((64, 64), 40.0)
    img[:, 32:] = 200.0
    if not bright_right:
        img = 240.0 - img
    mono = monogenic(img)
    r = 32
    # the edge lies between columns 31 and 32, the normal θ_n = 0 points along +u
    assert mono.normal[r, 31] == pytest.approx(0.0, abs=1e-3)
    phase = interpolated_phase_at_step(mono, r, 31)
    assert phase == pytest.approx(np.pi / 2 if bright_right else -np.pi / 2, abs=0.05)
    assert np.argmax(mono.amplitude[r, 24:40]) + 24 in (31, 32)


@pytest.mark.parametrize("bright", [True, False])
def test_line_phase_is_zero_or_pi(bright: bool) -> None:
    img = np.full((64, 64), 40.0)
    img[:, 31:34] = 200.0
    if not bright:
        img = 240.0 - img
    mono = monogenic(img)
    phase = float(mono.phase[32, 32])
    if bright:
        assert phase == pytest.approx(0.0, abs=0.05)
    else:
        assert abs(phase) == pytest.approx(np.pi, abs=0.05)
    assert np.argmax(mono.amplitude[32, 24:40]) + 24 == 32


@pytest.mark.parametrize("angle", [0.0, 20.0, 45.0, 75.0, 110.0, 160.0])
def test_orientation_is_the_edge_normal(angle: float) -> None:
    mono = monogenic(rotated_step(angle))
    c = 48
    normal = mono.normal[c - 1:c + 2, c - 1:c + 2]
    diff = np.angle(np.exp(2j * (normal - np.radians(angle % 180.0)))) / 2
    assert np.degrees(np.abs(diff)).max() < 3.5  # per pixel (antialiasing ripple)
    smoothed = 0.5 * np.angle(intrinsic_dimensionality(mono, 8.0).tensor[c, c])
    assert np.degrees(abs(np.angle(np.exp(2j * (smoothed - np.radians(angle)))) / 2)) < 1.0


def test_packed_riesz_equals_two_transforms() -> None:
    rng = np.random.default_rng(1)
    img = rng.random((40, 50))
    mono = monogenic(img, params=None)
    from ega.vision_backends.stereo.params import FilterParams

    p = FilterParams(pad=0)
    mono = monogenic(img, p)
    rows, cols = sfft.next_fast_len(40), sfft.next_fast_len(50)
    assert (rows, cols) == (40, 50)
    u = sfft.fftfreq(cols)[None, :]
    v = sfft.fftfreq(rows)[:, None]
    rad = np.hypot(u, v)
    rad[0, 0] = 1
    F = sfft.fft2(img) * log_gabor((rows, cols), p.wavelength, p.sigma_onf)
    h1 = sfft.ifft2(F * 1j * u / rad).real
    h2 = sfft.ifft2(F * 1j * v / rad).real
    assert np.allclose(mono.h1, h1, atol=1e-5)
    assert np.allclose(mono.h2, h2, atol=1e-5)


def test_idim_marks_edges_not_flat_or_corners() -> None:
    img = np.full((96, 96), 40.0)
    img[30:70, 30:70] = 200.0  # a square: four edges and four corners
    mono = monogenic(img)
    idim = intrinsic_dimensionality(mono, 8.0)
    assert np.allclose(idim.c0 + idim.c1 + idim.c2, 1.0, atol=1e-5)
    assert idim.c0[10, 10] > 0.9  # flat
    assert idim.c1[50, 30] > 0.5  # middle of an edge (the step is between 29 and 30)
    assert idim.c2[30, 30] > idim.c2[50, 30]  # a corner is more i2D than an edge
    ys, xs = np.nonzero(idim.candidates)
    on_edge = np.minimum(np.minimum(np.abs(xs - 29.5), np.abs(xs - 69.5)),
                         np.minimum(np.abs(ys - 29.5), np.abs(ys - 69.5)))
    assert len(xs) > 100 and on_edge.max() <= 1.0


def test_rgb_channels_see_an_edge_of_equal_luminance() -> None:
    """Green beside grey of the same luminance: no edge for the paper's luminance filter, a full
    one for ``channels = rgb``; on a grey image the two modes agree."""
    from ega.vision_backends.stereo.monogenic import luminance
    from ega.vision_backends.stereo.params import FilterParams

    green = np.array([60.0, 180.0, 90.0])
    grey = np.full(3, float(luminance(green[None, None])[0, 0]))
    img = np.empty((64, 64, 3))
    img[:, :32], img[:, 32:] = grey, green
    lum = monogenic(img.astype(np.uint8), FilterParams(channels="luminance"))
    rgb = monogenic(img.astype(np.uint8), FilterParams(channels="rgb"))
    row = slice(24, 40)
    assert lum.amplitude[32, row].max() < 1.0  # rounding to uint8 leaves < 1 grey level
    assert rgb.amplitude[32, row].max() > 20.0  # the green channel steps by more than 40
    assert np.argmax(rgb.amplitude[32, row]) + 24 in (31, 32)
    assert rgb.normal[32, 31] == pytest.approx(0.0, abs=1e-3)
    flat = np.repeat(rotated_step(30.0)[..., None], 3, axis=2).astype(np.uint8)
    a, b = (monogenic(flat, FilterParams(channels=c)) for c in ("luminance", "rgb"))
    for name in ("even", "h1", "h2", "amplitude"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=1e-3)
