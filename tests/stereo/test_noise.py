"""The sensor-noise model of the iD's noise threshold (``idim.noise = "sensor"``,
:mod:`ega.vision_backends.stereo.noise`): the estimate of σ on textured images, the filter's noise
gain, the amplitude distribution, and the threshold that follows the noise."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from ega.vision_backends.stereo.idim import intrinsic_dimensionality
from ega.vision_backends.stereo.monogenic import monogenic
from ega.vision_backends.stereo.noise import amplitude_cdf, amplitude_moments, sensor_sigma
from ega.vision_backends.stereo.params import FilterParams, IDimParams


def textured(seed: int = 0, h: int = 240, w: int = 320) -> np.ndarray:
    """A noiseless, strongly textured grey image (std ≈ 44 grey levels): a grating of 14 px
    wavelength, smooth blotches (white noise blurred by σ = 2 px) and a dozen rectangles with
    step edges of up to ±60."""
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:h, 0:w].astype(float)
    img = 128 + 40 * np.sin(2 * np.pi * (u * np.cos(0.5) + v * np.sin(0.5)) / 14.0)
    blob = cv2.GaussianBlur(rng.normal(0, 1, (h, w)), (0, 0), 2.0)
    img += 30 * blob / blob.std()
    for _ in range(12):
        x0, y0 = rng.integers(0, w - 40), rng.integers(0, h - 40)
        img[y0:y0 + rng.integers(10, 60), x0:x0 + rng.integers(10, 60)] += rng.uniform(-60, 60)
    return img


def noisy(img: np.ndarray, sigma: float, seed: int = 1) -> np.ndarray:
    """``img`` plus Gaussian noise of ``sigma``, rounded and clipped to uint8 as a camera's."""
    rng = np.random.default_rng(seed)
    return np.clip(np.rint(img + rng.normal(0.0, sigma, img.shape)), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("sigma", [1.0, 2.0, 4.0, 8.0])
def test_sigma_of_noise_on_a_textured_image(sigma: float) -> None:
    base = textured()
    assert sensor_sigma(noisy(base, sigma)) == pytest.approx(sigma, rel=0.2)
    # each colour channel its own texture and noise
    rgb = np.stack([noisy(textured(seed=c), sigma, seed=10 + c) for c in range(3)], axis=2)
    mono = monogenic(rgb)
    assert mono.noise is not None
    assert mono.noise.sigma == pytest.approx([sigma] * 3, rel=0.2)


def test_texture_alone_is_not_noise() -> None:
    """Noiseless but textured: σ is that of the uint8 rounding (1/√12 ≈ 0.29), not the
    texture's 44 grey levels; the amplitude's median (the older model) takes the texture for
    noise."""
    base = textured()
    assert sensor_sigma(base) < 0.3  # unrounded: the texture's own share
    assert sensor_sigma(noisy(base, 0.0)) < 0.5
    mono = monogenic(noisy(base, 0.0), FilterParams(channels="luminance"))
    sensor = intrinsic_dimensionality(mono, 8.0, IDimParams(noise="sensor")).noise
    median = intrinsic_dimensionality(mono, 8.0, IDimParams(noise="median")).noise
    assert sensor < 0.1 * median


def test_clipped_and_flat_images() -> None:
    assert sensor_sigma(np.full((50, 60), 255, np.uint8)) == 0.0  # all clipped
    assert sensor_sigma(np.full((50, 60), 90, np.uint8)) == 0.0
    assert sensor_sigma(np.zeros((2, 60))) == 0.0
    half = noisy(np.full((100, 100), 128.0), 3.0)
    half[:, :50] = 255  # saturated half: left out, not read as a noiseless area
    assert sensor_sigma(half) == pytest.approx(3.0, rel=0.1)


def test_amplitude_distribution() -> None:
    rng = np.random.default_rng(0)
    z = rng.normal(size=(3, 400_000))
    a = np.sqrt(z[0] ** 2 + (z[1] ** 2 + z[2] ** 2) / 2)
    for t in (0.5, 1.0, 2.0, 3.0):
        assert amplitude_cdf(np.array(t)) == pytest.approx(np.mean(a <= t), abs=3e-3)
    mean, std = amplitude_moments((1.0,))
    assert (mean, std) == (pytest.approx(a.mean(), rel=0.01), pytest.approx(a.std(), rel=0.01))
    b = np.maximum(a, 2.0 * a[::-1])  # the largest of two channels, scales 1 and 2
    mean, std = amplitude_moments((1.0, 2.0))
    assert (mean, std) == (pytest.approx(b.mean(), rel=0.01), pytest.approx(b.std(), rel=0.02))


@pytest.mark.parametrize("channels", ["luminance", "rgb"])
@pytest.mark.parametrize("wavelength", [6.0, 8.0, 12.0])
def test_filter_noise_gain(channels: str, wavelength: float) -> None:
    """White noise through the filter: the predicted mean and spread of the amplitude are the
    measured ones, and the even response carries the gain's variance."""
    rng = np.random.default_rng(3)
    sigma = 5.0
    img = rng.normal(128.0, sigma, (240, 320, 3))
    p = FilterParams(channels=channels, wavelength=wavelength)
    mono = monogenic(img, p)
    assert mono.noise is not None
    assert mono.amplitude.mean() == pytest.approx(mono.noise.mean, rel=0.03)
    assert mono.amplitude.std() == pytest.approx(mono.noise.std, rel=0.05)
    if channels == "luminance":
        # s_e² = σ_Y² Σ|B|²/N; the Riesz pair shares the same energy, half each
        s_e = np.std(mono.even)
        assert np.var(mono.h1) + np.var(mono.h2) == pytest.approx(s_e ** 2, rel=0.05)
        assert np.var(mono.h1) == pytest.approx(np.var(mono.h2), rel=0.05)


def test_threshold_follows_the_noise() -> None:
    """T scales with σ, and pure noise exceeds it at about the model's rate."""
    base = textured()
    thresholds = []
    for sigma in (2.0, 4.0, 8.0):
        img = np.stack([noisy(base, sigma, seed=s) for s in range(3)], axis=2)
        mono = monogenic(img)
        thresholds.append(intrinsic_dimensionality(mono, 8.0, IDimParams()).noise)
    assert thresholds[1] / thresholds[0] == pytest.approx(2.0, rel=0.15)
    assert thresholds[2] / thresholds[1] == pytest.approx(2.0, rel=0.15)
    rng = np.random.default_rng(5)
    pure = np.clip(np.rint(rng.normal(128.0, 6.0, (240, 320, 3))), 0, 255).astype(np.uint8)
    mono = monogenic(pure)
    d = intrinsic_dimensionality(mono, 8.0, IDimParams(noise_k=3.0))
    above = float(np.mean(mono.amplitude > d.noise))
    assert 1e-4 < above < 0.02  # the max of three amplitudes: ≈ 0.5 % beyond μ + 3σ
    assert d.candidates.sum() < 0.01 * pure.shape[0] * pure.shape[1]
    assert intrinsic_dimensionality(mono, 8.0, IDimParams(noise_k=0.0)).noise == 0.0


def test_unknown_noise_model_is_refused() -> None:
    from ega.errors import InputError
    from ega.vision_backends.stereo.params import StereoParams, parse_options

    assert parse_options(StereoParams(), {"idim.noise": "median"}).idim.noise == "median"
    with pytest.raises(InputError, match="sensor, median"):
        parse_options(StereoParams(), {"idim.noise": "rayleigh"})
