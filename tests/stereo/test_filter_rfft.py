"""The single-precision real-FFT monogenic filter against a double-precision complex reference
(the formulation before the speed-up), for even and odd FFT sizes."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft as sfft

from ega.vision_backends.stereo.idim import median_and_percentile
from ega.vision_backends.stereo.monogenic import _filters, log_gabor, monogenic
from ega.vision_backends.stereo.params import FilterParams


def _reference(img: np.ndarray, p: FilterParams) -> tuple[np.ndarray, ...]:
    """even, h1, h2 by full complex FFTs in float64 (no padding)."""
    rows, cols = img.shape
    u = sfft.fftfreq(cols)[None, :]
    v = sfft.fftfreq(rows)[:, None]
    rad = np.hypot(u, v)
    rad[0, 0] = 1.0
    band = sfft.fft2(img) * log_gabor((rows, cols), p.wavelength, p.sigma_onf)
    return (sfft.ifft2(band).real, sfft.ifft2(band * 1j * u / rad).real,
            sfft.ifft2(band * 1j * v / rad).real)


@pytest.mark.parametrize("shape", [(48, 64), (45, 75), (50, 81)])
def test_matches_the_double_precision_reference(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(3)
    img = 255.0 * rng.random(shape)
    p = FilterParams(pad=0)
    assert (sfft.next_fast_len(shape[0]), sfft.next_fast_len(shape[1])) == shape
    mono = monogenic(img, p)
    for got, want in zip((mono.even, mono.h1, mono.h2), _reference(img, p), strict=True):
        assert got.dtype == np.float32
        assert np.abs(got - want).max() < 1e-3 * np.abs(want).max()


def test_filters_are_cached_and_read_only() -> None:
    a = _filters(64, 80, 8.0, 0.55, 1, 2.0)
    assert a is _filters(64, 80, 8.0, 0.55, 1, 2.0)
    assert a[0].shape == (64, 41) and not a[0].flags.writeable


def test_median_and_percentile_agree_with_numpy() -> None:
    rng = np.random.default_rng(0)
    for n in (1, 2, 7, 1000, 1001):
        x = rng.random(n).astype(np.float32)
        med, pct = median_and_percentile(x, 95.0)
        assert med == pytest.approx(float(np.median(x)), rel=1e-6)
        assert pct == pytest.approx(float(np.percentile(x, 95.0)), rel=1e-6)
