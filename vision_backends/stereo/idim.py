"""Intrinsic dimensionality: which pixels are edges (Krüger & Felsberg 2003; notes §3).

The iD triangle i0D = (0, 0), i1D = (1, 0), i2D = (1, 1) is spanned by the normalised magnitude
x = (A − T)⁺ / ((A − T)⁺ + A_ref), T a noise threshold, and the orientation variance y = x·ov,
with ov = 1 − |⟨(h₁ + i h₂)²⟩| / ⟨h₁² + h₂²⟩ over a Gaussian window (the structure tensor of
the Riesz components, the equivalent choice of the notes). Barycentric confidences:
c0 = 1 − x, c1 = x − y, c2 = y.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.monogenic import Monogenic
from ega.vision_backends.stereo.params import IDimParams

F32 = NDArray[np.float32]


@dataclass(frozen=True, eq=False)
class IntrinsicDim:
    """Per-pixel iD confidences and the edge candidates of one image, (H, W) each.

    Attributes:
        c0, c1, c2: barycentric confidences of i0D, i1D, i2D (sum 1).
        tensor: complex64 ⟨(h₁ + i h₂)²⟩ over the window; its argument / 2 is the smoothed
            normal orientation [rad].
        candidates: bool, i1D-dominant pixels that are local maxima of A along the normal.
        reference: A_ref, the magnitude normalisation (luminance units).
        noise: T, the noise threshold subtracted from A (luminance units).
    """

    c0: F32
    c1: F32
    c2: F32
    tensor: NDArray[np.complex64]
    candidates: NDArray[np.bool_]
    reference: float
    noise: float = 0.0


def _blur(img: F32, sigma: float) -> F32:
    out = cv2.GaussianBlur(img, (0, 0), sigmaX=sigma, sigmaY=sigma,
                           borderType=cv2.BORDER_REFLECT)
    return np.asarray(out, dtype=np.float32)


def sample(img: NDArray, u: NDArray, v: NDArray) -> NDArray[np.float32]:
    """Bilinear samples of ``img`` (H, W[, C]) at pixel coordinates ``u``, ``v`` (any shape);
    outside the image the border value is repeated."""
    shape = np.shape(u)
    flat_u = np.asarray(u, np.float32).reshape(-1)
    flat_v = np.asarray(v, np.float32).reshape(-1)
    n = flat_u.size
    cols = 1024
    rows = max(1, -(-n // cols))
    mu = np.zeros(rows * cols, np.float32)
    mv = np.zeros(rows * cols, np.float32)
    mu[:n], mv[:n] = flat_u, flat_v
    src = np.ascontiguousarray(img, dtype=np.float32)
    out = cv2.remap(src, mu.reshape(rows, cols), mv.reshape(rows, cols), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    channels = () if src.ndim == 2 else (src.shape[2],)
    flat = np.asarray(out, dtype=np.float32).reshape(rows * cols, *channels)
    return flat[:n].reshape(*shape, *channels)


def noise_threshold(amplitude: NDArray, k: float) -> float:
    """T = μ + k·σ of the amplitude of noise, from a Rayleigh fit to the median amplitude
    (Kovesi's estimate: most pixels carry only noise), in the amplitude's units."""
    if k <= 0:
        return 0.0
    sigma_r = float(np.median(amplitude)) / np.sqrt(np.log(4.0))
    return sigma_r * (np.sqrt(np.pi / 2.0) + k * np.sqrt((4.0 - np.pi) / 2.0))


def intrinsic_dimensionality(mono: Monogenic, wavelength: float,
                             params: IDimParams | None = None) -> IntrinsicDim:
    """iD confidences and non-maximum-suppressed edge candidates of ``mono``.

    ``wavelength`` is the filter's λ₀ [px]; the window σ_w defaults to λ₀/2.
    """
    p = params or IDimParams()
    sigma = p.window_sigma if p.window_sigma is not None else 0.5 * wavelength
    a = mono.amplitude
    noise = noise_threshold(a, p.noise_k)
    signal = np.maximum(a - np.float32(noise), np.float32(0.0))
    ref = max(float(p.magnitude_scale * np.percentile(signal, p.magnitude_percentile)),
              float(p.magnitude_floor))
    x = signal / (signal + np.float32(ref))
    h1, h2 = mono.h1, mono.h2
    t_re = _blur(h1 * h1 - h2 * h2, sigma)
    t_im = _blur(2.0 * h1 * h2, sigma)
    energy = _blur(h1 * h1 + h2 * h2, sigma)
    coherence = np.hypot(t_re, t_im) / np.maximum(energy, np.float32(1e-12))
    ov = np.clip(1.0 - coherence, 0.0, 1.0).astype(np.float32)
    y = x * ov
    c0, c1, c2 = 1.0 - x, x - y, y
    # Non-maximum suppression of A along the normal θ_n (bilinear neighbours at ±1 px).
    hgt, wid = a.shape
    vv, uu = np.mgrid[0:hgt, 0:wid].astype(np.float32)
    nu, nv = np.cos(mono.normal), np.sin(mono.normal)
    a_plus = cv2.remap(a, uu + nu, vv + nv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    a_minus = cv2.remap(a, uu - nu, vv - nv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    ridge = (a >= a_plus) & (a > a_minus)
    dominant = (c1 >= p.i1d_threshold) & (c1 >= c0) & (c1 >= c2)
    tensor = (t_re + 1j * t_im).astype(np.complex64)
    return IntrinsicDim(c0.astype(np.float32), c1.astype(np.float32), c2.astype(np.float32),
                        tensor, ridge & dominant, ref, noise)
