"""The sensor's noise and what it makes of the monogenic amplitude.

The noise threshold T of the iD (``idim.noise = "sensor"``) comes from the image's own noise,
not from the amplitude's statistics (on a textured image most pixels carry texture, so the
amplitude's median is texture, not noise):

1. σ, the standard deviation of the sensor's (white, Gaussian) noise, per filtered channel:
   Immerkær's fast estimate (1996) — the 3 × 3 mask N = [[1, −2, 1], [−2, 4, −2], [1, −2, 1]]
   (the difference of two Laplacians, blind to linear and, nearly, to quadratic intensity:
   smooth shading and texture coarser than a few px), σ = √(π/2) / 6 · mean |I ∗ N| — taken,
   as in Tai & Yang (2008), over the pixels that are not edges: the 90 % of lowest gradient
   magnitude (|∂u| + |∂v| of the Sobel), and away from clipped (0 or 255) values, where the
   noise is cut off.
2. The filter's noise gain: white noise of variance σ² leaves the band-pass with variance
   s_e² = σ² · Σ|B(f)|² / N over the FFT grid (Parseval); the Riesz components together carry
   the same energy, s₁² + s₂² = s_e², split equally by the filter's rotational symmetry.
3. The amplitude of noise: A² = s_e² (Z₀² + (Z₁² + Z₂²)/2) with independent standard normal
   Z (the even and odd responses of a symmetric filter are uncorrelated), whose distribution
   function is F(t) = erf(t/√2) − (2/√π) e^{−t²/2} D(t/√2), D Dawson's integral (t in units
   of s_e). With the colour channels the amplitude kept is the largest of the three, whose
   distribution is the product of the channels' F (independent noise per channel; correlated
   noise makes the true maximum smaller, so T errs on the safe side).

T = μ + k·σ_A of that distribution (``idim.noise_k`` = k, as in the median model).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.special import dawsn, erf

F32 = NDArray[np.float32]

_IMMERKAER = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)
EDGE_FRACTION = 0.1
"""The share of the pixels with the largest gradient left out of the noise estimate."""


@dataclass(frozen=True)
class AmplitudeNoise:
    """The sensor noise of one image and the monogenic amplitude it produces.

    Attributes:
        sigma: σ of the sensor noise of each filtered channel (grey levels, 0–255).
        mean, std: mean and standard deviation of the amplitude A at a pixel with noise only
            (for the colour channels: of the largest of the three amplitudes).
    """

    sigma: tuple[float, ...]
    mean: float
    std: float

    def threshold(self, k: float) -> float:
        """T = mean + k · std (0 for k ≤ 0)."""
        return 0.0 if k <= 0 else self.mean + k * self.std


def sensor_sigma(image: NDArray) -> float:
    """σ of white Gaussian noise in a grey (H, W) image (grey levels), by Immerkær's mask over
    the non-edge, unclipped pixels (module docstring); 0 for images smaller than 3 × 3 or
    without such pixels. uint8 images are filtered in 16-bit integers (exact, and faster)."""
    img = np.asarray(image)
    if img.dtype != np.uint8:
        img = img.astype(np.float32, copy=False)
    img = np.ascontiguousarray(img)
    if img.ndim != 2 or min(img.shape) < 3:
        return 0.0
    depth = cv2.CV_16S if img.dtype == np.uint8 else cv2.CV_32F
    # in place where possible: a fresh image-sized array can cost more than the filter itself
    r = cv2.filter2D(img, depth, _IMMERKAER)
    np.abs(r, out=r)
    grad = cv2.Sobel(img, depth, 1, 0)
    gy = cv2.Sobel(img, depth, 0, 1)
    np.abs(grad, out=grad)
    np.abs(gy, out=gy)
    cv2.add(grad, gy, dst=grad)
    # unclipped: every pixel of the 3 × 3 neighbourhood strictly inside (0, 255)
    usable = cv2.erode(cv2.inRange(img, 0.5, 254.5), np.ones((3, 3), np.uint8))
    usable[[0, -1], :] = 0
    usable[:, [0, -1]] = 0
    # the gradient limit of the edge pixels, from every third row and column (enough for a
    # quantile, and 9× fewer values to sort)
    sub = grad[::3, ::3][usable[::3, ::3] > 0]
    if sub.size == 0:
        return 0.0
    kth = min(sub.size - 1, int((1.0 - EDGE_FRACTION) * sub.size))
    limit = float(np.partition(sub, kth)[kth])
    keep = cv2.bitwise_and(usable, (grad <= limit).view(np.uint8))
    if cv2.countNonZero(keep) == 0:
        return 0.0
    return float(np.sqrt(np.pi / 2.0) / 6.0 * cv2.mean(r, mask=keep)[0])


def noise_gain(band: NDArray, cols: int) -> float:
    """s_e / σ of a band-pass given on the half-plane grid of ``rfft2`` of an image ``cols``
    wide: √(Σ|B|² / N) over the full grid (Parseval)."""
    power = np.abs(np.asarray(band)) ** 2
    weight = np.full(power.shape[1], 2.0)
    weight[0] = 1.0
    if cols % 2 == 0:
        weight[-1] = 1.0
    return float(np.sqrt((power * weight).sum() / (power.shape[0] * cols)))


def amplitude_cdf(t: NDArray) -> NDArray[np.float64]:
    """P(A ≤ t) for A = √(Z₀² + (Z₁² + Z₂²)/2), Z standard normal (t ≥ 0)."""
    x = np.asarray(t, dtype=np.float64) / np.sqrt(2.0)
    return np.clip(erf(x) - 2.0 / np.sqrt(np.pi) * np.exp(-x * x) * dawsn(x), 0.0, 1.0)


@lru_cache(maxsize=64)
def amplitude_moments(scales: tuple[float, ...]) -> tuple[float, float]:
    """Mean and standard deviation of the largest of independent amplitudes s_c · A (A as in
    :func:`amplitude_cdf`, one per channel scale s_c > 0; an empty or all-zero tuple → 0)."""
    s = np.array([x for x in scales if x > 0.0], dtype=np.float64)
    if s.size == 0:
        return 0.0, 0.0
    t = np.linspace(0.0, 12.0 * s.max(), 4097)
    survival = 1.0 - np.prod(amplitude_cdf(t[:, None] / s[None, :]), axis=1)
    mean = float(np.trapezoid(survival, t))
    second = float(np.trapezoid(2.0 * t * survival, t))
    return mean, float(np.sqrt(max(second - mean * mean, 0.0)))


def amplitude_noise(sigmas: tuple[float, ...], gain: float) -> AmplitudeNoise:
    """The :class:`AmplitudeNoise` of channels with sensor noise ``sigmas`` through a filter of
    noise gain ``gain`` (:func:`noise_gain`)."""
    mean, std = amplitude_moments(tuple(round(gain * s, 6) for s in sigmas))
    return AmplitudeNoise(tuple(sigmas), mean, std)
