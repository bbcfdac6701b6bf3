"""Intrinsic dimensionality: which pixels are edges (Krüger & Felsberg 2003; notes §3).

The iD triangle i0D = (0, 0), i1D = (1, 0), i2D = (1, 1) is spanned by the normalised magnitude
x = (A − T)⁺ / ((A − T)⁺ + A_ref), T a noise threshold (``idim.noise``: from the sensor's noise,
:mod:`~ega.vision_backends.stereo.noise`, or from the median amplitude), and the orientation
variance y = x·ov, with ov = 1 − |⟨(h₁ + i h₂)²⟩| / ⟨h₁² + h₂²⟩ over a Gaussian window (the
structure tensor of the Riesz components, the equivalent choice of the notes). Barycentric
confidences:
c0 = 1 − x, c1 = x − y, c2 = y.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.stereo.monogenic import Monogenic, normal_orientation
from ega.vision_backends.stereo.params import IDimParams

F32 = NDArray[np.float32]


@dataclass(frozen=True, eq=False)
class IntrinsicDim:
    """Per-pixel iD confidences and the edge candidates of one image, (H, W) each.

    Attributes:
        c0, c1, c2: barycentric confidences of i0D, i1D, i2D (sum 1).
        tensor_real, tensor_imag: ⟨(h₁ + i h₂)²⟩ over the window, real and imaginary part
            (float32); the argument / 2 of ``tensor`` is the smoothed normal orientation [rad].
        candidates: bool, i1D-dominant pixels that are local maxima of A along the normal.
        reference: A_ref, the magnitude normalisation (luminance units).
        noise: T, the noise threshold subtracted from A (luminance units).
    """

    c0: F32
    c1: F32
    c2: F32
    tensor_real: F32
    tensor_imag: F32
    candidates: NDArray[np.bool_]
    reference: float
    noise: float = 0.0

    @cached_property
    def tensor(self) -> NDArray[np.complex64]:
        """The complex64 ⟨(h₁ + i h₂)²⟩ (computed on first use)."""
        out = np.empty(self.tensor_real.shape, np.complex64)
        out.real, out.imag = self.tensor_real, self.tensor_imag
        return out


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


def nearest_pixel(uv: NDArray, shape: tuple[int, ...]) -> tuple[NDArray[np.int64],
                                                                 NDArray[np.int64]]:
    """(u, v) integer indices of the pixels nearest to ``uv`` (N, 2) [px], clipped into an
    image of ``shape`` (H, W, ...)."""
    h, w = shape[:2]
    return (np.clip(np.rint(uv[:, 0]).astype(np.int64), 0, w - 1),
            np.clip(np.rint(uv[:, 1]).astype(np.int64), 0, h - 1))


def noise_threshold(amplitude: NDArray, k: float, median: float | None = None) -> float:
    """T = μ + k·σ of the amplitude of noise, from a Rayleigh fit to the median amplitude
    (Kovesi's estimate: most pixels carry only noise), in the amplitude's units; ``median``
    of ``amplitude`` when already known."""
    if k <= 0:
        return 0.0
    med = float(np.median(amplitude)) if median is None else median
    sigma_r = med / np.sqrt(np.log(4.0))
    return sigma_r * (np.sqrt(np.pi / 2.0) + k * np.sqrt((4.0 - np.pi) / 2.0))


def order_statistics(values: NDArray, ks: list[int]) -> list[float]:
    """The ``ks``-th smallest of ``values`` (0-based ranks, as ``np.partition``). Only the
    values above a bound taken from every 16th value (2 % of the ranks below the lowest k) are
    partitioned, when the bound holds; all of them otherwise (exact either way)."""
    flat = np.asarray(values).ravel()
    n, k_min = flat.size, min(ks)
    sub = flat[::16]
    j = int(max(k_min / n - 0.02, 0.0) * (sub.size - 1))
    upper = flat[flat >= np.partition(sub, j)[j]]
    below = n - upper.size
    if below > k_min:  # more values under the bound than the sample suggested
        upper, below = flat, 0
    ranks = [k - below for k in ks]
    part = np.partition(upper, sorted(set(ranks)))
    return [float(part[k]) for k in ranks]


def percentile(values: NDArray, q: float) -> float:
    """``np.percentile(values, q)`` (linear interpolation, q in %) by
    :func:`order_statistics`."""
    n = np.size(values)
    pos = q / 100.0 * (n - 1)
    lo = int(np.floor(pos))
    a, b = order_statistics(values, [lo, min(lo + 1, n - 1)])
    return a + (b - a) * (pos - lo)


def median_and_percentile(values: NDArray, q: float) -> tuple[float, float]:
    """``np.median(values)`` and ``np.percentile(values, q)`` (linear interpolation, q in %)
    from one partial sort."""
    n = np.size(values)
    pos = q / 100.0 * (n - 1)
    lo = int(np.floor(pos))
    m0, m1, a, b = order_statistics(values, [(n - 1) // 2, n // 2, lo, min(lo + 1, n - 1)])
    return 0.5 * (m0 + m1), a + (b - a) * (pos - lo)


def intrinsic_dimensionality(mono: Monogenic, wavelength: float,
                             params: IDimParams | None = None) -> IntrinsicDim:
    """iD confidences and non-maximum-suppressed edge candidates of ``mono``.

    ``wavelength`` is the filter's λ₀ [px]; the window σ_w defaults to λ₀/2.
    """
    p = params or IDimParams()
    sigma = p.window_sigma if p.window_sigma is not None else 0.5 * wavelength
    a = mono.amplitude
    if a.size == 0:
        raise ValueError("intrinsic_dimensionality: empty image")
    # The noise threshold T may need the median of A, A_ref needs a percentile of (A − T)⁺;
    # (A − T)⁺ is monotone in A, so its percentile is that of A shifted.
    if p.noise == "median":
        median, pct = median_and_percentile(a, p.magnitude_percentile)
        noise = noise_threshold(a, p.noise_k, median)
    elif p.noise == "sensor":
        if mono.noise is None:
            raise ValueError("intrinsic_dimensionality: idim.noise='sensor' needs the "
                             "monogenic signal's noise estimate (Monogenic.noise)")
        noise = mono.noise.threshold(p.noise_k)
        pct = percentile(a, p.magnitude_percentile)
    else:
        raise ValueError(f"intrinsic_dimensionality: unknown noise model {p.noise!r}")
    ref = max(float(p.magnitude_scale * max(pct - noise, 0.0)), float(p.magnitude_floor))
    # x = (A − T)⁺ / ((A − T)⁺ + A_ref), in place
    signal = a - np.float32(noise)
    np.maximum(signal, np.float32(0.0), out=signal)
    x = signal + np.float32(ref)
    np.divide(signal, x, out=x)
    h1, h2 = mono.h1, mono.h2
    h11, h22 = h1 * h1, h2 * h2
    t_re = _blur(h11 - h22, sigma)
    t_im = _blur(np.float32(2.0) * h1 * h2, sigma)
    np.add(h11, h22, out=h11)
    energy = _blur(h11, sigma)
    # ov = clip(1 − |t| / max(energy, ε), 0, 1); y = x·ov
    coherence = t_re * t_re
    np.multiply(t_im, t_im, out=h22)
    np.add(coherence, h22, out=coherence)
    np.sqrt(coherence, out=coherence)
    np.maximum(energy, np.float32(1e-12), out=energy)
    np.divide(coherence, energy, out=coherence)
    ov = np.subtract(np.float32(1.0), coherence, out=coherence)
    np.clip(ov, np.float32(0.0), np.float32(1.0), out=ov)
    y = np.multiply(x, ov, out=ov)
    c0, c1, c2 = np.float32(1.0) - x, x - y, y
    dominant = c1 >= p.i1d_threshold
    dominant &= c1 >= c0
    dominant &= c1 >= c2
    # Non-maximum suppression of A along the normal θ_n (bilinear neighbours at ±1 px), at the
    # i1D-dominant pixels only (the others cannot be candidates).
    at = np.flatnonzero(dominant)
    vs, us = np.divmod(at, a.shape[1])
    normal = normal_orientation(h1.ravel()[at], h2.ravel()[at])
    nu, nv = np.cos(normal), np.sin(normal)
    u, v = us.astype(np.float32), vs.astype(np.float32)
    a0 = a.ravel()[at]
    ridge = (a0 >= sample(a, u + nu, v + nv)) & (a0 > sample(a, u - nu, v - nv))
    candidates = np.zeros(a.shape, dtype=bool)
    candidates.ravel()[at[ridge]] = True
    return IntrinsicDim(c0, c1, c2, t_re, t_im, candidates, ref, noise)
