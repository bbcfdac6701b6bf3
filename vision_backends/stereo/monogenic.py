"""The monogenic signal of a log-Gabor band-passed image (Felsberg & Sommer 2001; notes §2).

Conventions: pixels (u, v) with v down; the Riesz components h₁ (along u) and h₂ (along v).
For a unit normal n = (n_u, n_v) the odd response is h·n and the local phase
ω = atan2(h·n, f_b): 0 on a bright line, π on a dark line, +π/2 on a dark→bright step along n
and −π/2 on a bright→dark step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray

from ega.vision_backends.stereo.params import FilterParams

F32 = NDArray[np.float32]


@dataclass(frozen=True, eq=False)
class Monogenic:
    """Per-pixel monogenic responses of one image, all (H, W) float32.

    Attributes:
        even: f_b, the band-passed image (luminance units, 0–255 scale).
        h1, h2: Riesz components along u (right) and v (down).
        amplitude: A = √(f_b² + h₁² + h₂²).
        normal: θ_n = atan2(h₂, h₁) mod π ∈ [0, π) [rad], the orientation of the structure's
            normal (measured from +u towards +v, i.e. clockwise on screen).
        phase: ω = atan2(h₁ cos θ_n + h₂ sin θ_n, f_b) ∈ (−π, π] [rad], relative to θ_n.
    """

    even: F32
    h1: F32
    h2: F32
    amplitude: F32
    normal: F32
    phase: F32


def luminance(rgb: NDArray) -> F32:
    """(H, W) float32 Y = 0.299 R + 0.587 G + 0.114 B of an RGB uint8 (or float) image."""
    img = np.asarray(rgb)
    if img.ndim == 2:
        return img.astype(np.float32)
    return (img[..., :3].astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32))


def log_gabor(shape: tuple[int, int], wavelength: float, sigma_onf: float) -> NDArray[np.float64]:
    """(H, W) radial log-Gabor transfer function centred on 1/``wavelength`` cycles/px.

    The DC term and, for even sizes, the Nyquist row and column are zero, so that the packed
    Riesz transform of :func:`monogenic` is exact.
    """
    rows, cols = shape
    u = sfft.fftfreq(cols)[None, :]
    v = sfft.fftfreq(rows)[:, None]
    rad = np.hypot(u, v)
    rad[0, 0] = 1.0
    lg = np.exp(-np.log(rad * wavelength) ** 2 / (2.0 * np.log(sigma_onf) ** 2))
    lg[0, 0] = 0.0
    if cols % 2 == 0:
        lg[:, cols // 2] = 0.0
    if rows % 2 == 0:
        lg[rows // 2, :] = 0.0
    return lg


def monogenic(image: NDArray, params: FilterParams | None = None) -> Monogenic:
    """Monogenic signal of a grey (H, W) or RGB (H, W, 3) image (RGB → luminance).

    The image is mirror-padded by ``params.pad`` px and the FFT size rounded up to a fast
    length; one complex FFT forward and two back (even, packed h₁ + i h₂) per scale.
    """
    p = params or FilterParams()
    img = luminance(image).astype(np.float64)
    h, w = img.shape
    pad = int(p.pad)
    rows, cols = sfft.next_fast_len(h + 2 * pad), sfft.next_fast_len(w + 2 * pad)
    padded = np.pad(img, ((pad, rows - h - pad), (pad, cols - w - pad)), mode="symmetric")
    spectrum = sfft.fft2(padded, workers=-1)
    u = sfft.fftfreq(cols)[None, :]
    v = sfft.fftfreq(rows)[:, None]
    rad = np.hypot(u, v)
    rad[0, 0] = 1.0
    riesz = (1j * u - v) / rad  # packed: real part → h1 (u), imaginary part → h2 (v)
    filt = np.zeros((rows, cols))
    for k in range(max(1, int(p.n_scales))):
        filt += log_gabor((rows, cols), p.wavelength * p.scale_mult ** k, p.sigma_onf)
    band = spectrum * filt
    even = sfft.ifft2(band, workers=-1).real
    odd = sfft.ifft2(band * riesz, workers=-1)
    crop = (slice(pad, pad + h), slice(pad, pad + w))
    f = even[crop].astype(np.float32)
    h1 = odd.real[crop].astype(np.float32)
    h2 = odd.imag[crop].astype(np.float32)
    amplitude = np.sqrt(f * f + h1 * h1 + h2 * h2)
    normal = np.mod(np.arctan2(h2, h1), np.float32(np.pi))
    normal[normal >= np.float32(np.pi)] = 0.0  # float32 rounding of mod(−0⁻, π)
    phase = np.arctan2(h1 * np.cos(normal) + h2 * np.sin(normal), f).astype(np.float32)
    return Monogenic(f, h1, h2, amplitude, normal, phase)
