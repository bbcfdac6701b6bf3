"""The monogenic signal of a log-Gabor band-passed image (Felsberg & Sommer 2001; notes §2).

Conventions: pixels (u, v) with v down; the Riesz components h₁ (along u) and h₂ (along v).
For a unit normal n = (n_u, n_v) the odd response is h·n and the local phase
ω = atan2(h·n, f_b): 0 on a bright line, π on a dark line, +π/2 on a dark→bright step along n
and −π/2 on a bright→dark step.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import cv2
import numpy as np
import scipy.fft as sfft
from numpy.typing import NDArray

from ega.vision_backends.stereo.noise import (
    AmplitudeNoise,
    amplitude_noise,
    noise_gain,
    sensor_sigma,
)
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
            normal (measured from +u towards +v, i.e. clockwise on screen); computed on first
            use (the pipeline needs it only at a few pixels: :func:`normal_orientation`).
        phase: ω = atan2(h₁ cos θ_n + h₂ sin θ_n, f_b) ∈ (−π, π] [rad], relative to θ_n;
            computed on first use.
        noise: the image's sensor noise and the amplitude it produces
            (:mod:`~ega.vision_backends.stereo.noise`); None when not estimated.
    """

    even: F32
    h1: F32
    h2: F32
    amplitude: F32
    noise: AmplitudeNoise | None = None

    @cached_property
    def normal(self) -> F32:
        """θ_n of every pixel (see the class docstring)."""
        return normal_orientation(self.h1, self.h2)

    @cached_property
    def phase(self) -> F32:
        """ω of every pixel (see the class docstring)."""
        normal = self.normal
        h1, h2 = self.h1, self.h2
        return np.arctan2(h1 * np.cos(normal) + h2 * np.sin(normal),
                          self.even).astype(np.float32)


def normal_orientation(h1: F32, h2: F32) -> F32:
    """θ_n = atan2(h₂, h₁) mod π ∈ [0, π) of Riesz components of any shape (float32)."""
    normal = np.arctan2(h2, h1)  # mod π below; np.mod is ~10× slower than this
    np.add(normal, np.float32(np.pi), out=normal, where=normal < 0)
    normal[normal >= np.float32(np.pi)] = 0.0  # atan2 = π, and float32 rounding of −0⁻ + π
    return normal


def luminance(rgb: NDArray) -> F32:
    """(H, W) float32 Y = 0.299 R + 0.587 G + 0.114 B of an RGB uint8 (or float) image."""
    img = np.asarray(rgb)
    if img.ndim == 2:
        return img.astype(np.float32)
    return (img[..., :3].astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32))


def _radial_log_gabor(u: NDArray, v: NDArray, wavelength: float,
                      sigma_onf: float) -> NDArray[np.float64]:
    """Log-Gabor of the radius √(u² + v²) (cycles/px) of broadcastable frequency grids; 0 at
    DC."""
    rad = np.hypot(u, v)
    rad.flat[0] = 1.0  # DC sits at index (0, 0) of fftfreq / rfftfreq grids
    lg = np.exp(-np.log(rad * wavelength) ** 2 / (2.0 * np.log(sigma_onf) ** 2))
    lg.flat[0] = 0.0
    return lg


def log_gabor(shape: tuple[int, int], wavelength: float, sigma_onf: float) -> NDArray[np.float64]:
    """(H, W) radial log-Gabor transfer function centred on 1/``wavelength`` cycles/px.

    The DC term and, for even sizes, the Nyquist row and column are zero, so that the Riesz
    transform of :func:`monogenic` is exact (real, odd-symmetric responses).
    """
    rows, cols = shape
    lg = _radial_log_gabor(sfft.fftfreq(cols)[None, :], sfft.fftfreq(rows)[:, None],
                           wavelength, sigma_onf)
    if cols % 2 == 0:
        lg[:, cols // 2] = 0.0
    if rows % 2 == 0:
        lg[rows // 2, :] = 0.0
    return lg


@lru_cache(maxsize=8)
def _filters(rows: int, cols: int, wavelength: float, sigma_onf: float, n_scales: int,
             scale_mult: float) -> tuple[NDArray[np.complex64], ...]:
    """The band-pass F and the band-passed Riesz kernels F·iu/|f|, F·iv/|f| on the half-plane
    grid of ``rfft2`` of a (rows, cols) image (complex64, cached per size and parameters)."""
    u = sfft.rfftfreq(cols)[None, :]
    v = sfft.fftfreq(rows)[:, None]
    band = np.zeros((rows, u.shape[1]))
    for k in range(max(1, n_scales)):
        band += _radial_log_gabor(u, v, wavelength * scale_mult ** k, sigma_onf)
    if cols % 2 == 0:
        band[:, -1] = 0.0  # the Nyquist column of the half plane
    if rows % 2 == 0:
        band[rows // 2, :] = 0.0
    rad = np.hypot(u, v)
    rad[0, 0] = 1.0
    out = (band.astype(np.complex64), (band * 1j * u / rad).astype(np.complex64),
           (band * 1j * v / rad).astype(np.complex64))
    for a in out:
        a.flags.writeable = False
    return out


def monogenic(image: NDArray, params: FilterParams | None = None) -> Monogenic:
    """Monogenic signal of a grey (H, W) or RGB (H, W, 3) image (RGB → luminance).

    The image is mirror-padded by ``params.pad`` px and the FFT size rounded up to a fast
    length; one real DFT forward and three back (even, h₁, h₂) in single precision, with the
    filters precomputed once per image size (OpenCV's DFT, on as many threads as
    ``cv2.setNumThreads`` allows).
    """
    p = params or FilterParams()
    img = np.asarray(image)
    if p.channels == "rgb" and img.ndim == 3:
        planes = [np.ascontiguousarray(img[..., c]) for c in range(3)]
        mono = _strongest(tuple(_monogenic(plane.astype(np.float32), p) for plane in planes))
    else:
        planes = [luminance(img)]
        mono = _assemble(*_monogenic(planes[0], p))
    gain = _noise_gain(*_fft_shape(planes[0].shape, p), float(p.wavelength),
                       float(p.sigma_onf), int(p.n_scales), float(p.scale_mult))
    noise = amplitude_noise(tuple(sensor_sigma(plane) for plane in planes), gain)
    return Monogenic(mono.even, mono.h1, mono.h2, mono.amplitude, noise)


def _fft_shape(shape: tuple[int, ...], p: FilterParams) -> tuple[int, int]:
    """(rows, cols) of the FFT of an image of ``shape`` mirror-padded by ``p.pad``."""
    pad = int(p.pad)
    return sfft.next_fast_len(shape[0] + 2 * pad), sfft.next_fast_len(shape[1] + 2 * pad)


@lru_cache(maxsize=8)
def _noise_gain(rows: int, cols: int, wavelength: float, sigma_onf: float, n_scales: int,
                scale_mult: float) -> float:
    """s_e / σ of the band-pass of :func:`_filters` (:func:`~ega.vision_backends.stereo.noise.
    noise_gain`)."""
    band = _filters(rows, cols, wavelength, sigma_onf, n_scales, scale_mult)[0]
    return noise_gain(band, cols)


def _strongest(channels: tuple[tuple[F32, F32, F32], ...]) -> Monogenic:
    """The monogenic signal of the channel with the largest amplitude at each pixel (the first
    such channel on ties, as ``argmax``); built in the first channel's arrays."""
    f, h1, h2 = channels[0]
    best = [f, h1, h2, _amplitude(f, h1, h2)]
    for g, g1, g2 in channels[1:]:
        a = _amplitude(g, g1, g2)
        better = (a > best[3]).view(np.uint8)
        # OpenCV's masked copy, in place: several times faster than np.copyto(where=...)
        best = [np.asarray(cv2.copyTo(src, better, dst))
                for dst, src in zip(best, (g, g1, g2, a), strict=True)]
    even, r1, r2, amplitude = best
    return Monogenic(even, r1, r2, amplitude)


@lru_cache(maxsize=8)
def _packed_filters(rows: int, cols: int, wavelength: float, sigma_onf: float, n_scales: int,
                    scale_mult: float) -> tuple[F32, ...]:
    """The three kernels of :func:`_filters` as OpenCV packs the spectrum of a real image
    (CCS, float32): each is the spectrum of a real kernel (the band-pass is real and even, the
    Riesz kernels Hermitian), so its inverse is real and ``cv2.dft`` of that gives the
    packed form exactly up to rounding."""
    out = []
    for half in _filters(rows, cols, wavelength, sigma_onf, n_scales, scale_mult):
        kernel = sfft.irfft2(half.astype(np.complex128), s=(rows, cols))
        packed = np.asarray(cv2.dft(kernel), dtype=np.float32)
        packed.flags.writeable = False
        out.append(packed)
    return tuple(out)


def _monogenic(img: F32, p: FilterParams) -> tuple[F32, F32, F32]:
    """(even, h₁, h₂) of one grey float32 image: one forward and three inverse real DFTs
    with OpenCV in its packed (CCS) layout, about twice as fast as ``scipy.fft`` on one core
    (0.8 + 3 × 1.1 ms against 1.9 + 3 × 2.1 ms for a 640 × 480 image)."""
    h, w = img.shape
    pad = int(p.pad)
    rows, cols = _fft_shape(img.shape, p)
    padded = cv2.copyMakeBorder(img, pad, rows - h - pad, pad, cols - w - pad,
                                cv2.BORDER_REFLECT)  # = numpy's "symmetric"
    spectrum = cv2.dft(padded)
    kernels = _packed_filters(rows, cols, float(p.wavelength), float(p.sigma_onf),
                              int(p.n_scales), float(p.scale_mult))
    f, h1, h2 = (np.ascontiguousarray(cv2.idft(cv2.mulSpectrums(spectrum, k, 0),
                                               flags=cv2.DFT_REAL_OUTPUT | cv2.DFT_SCALE)
                                      [pad:pad + h, pad:pad + w], dtype=np.float32)
                 for k in kernels)
    return f, h1, h2


def _amplitude(f: F32, h1: F32, h2: F32) -> F32:
    """A = √(f² + h₁² + h₂²), elementwise."""
    return np.sqrt(f * f + h1 * h1 + h2 * h2)


def _assemble(f: F32, h1: F32, h2: F32) -> Monogenic:
    """The :class:`Monogenic` of the responses (amplitude computed here)."""
    return Monogenic(f, h1, h2, _amplitude(f, h1, h2))
