"""The oracle's optional, seeded noise model (parameters and formulas: :class:`NoiseParams`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.oracle.params import NoiseParams

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Noisy:
    """Perturbed positions (N, 3) [m], unit directions (N, 3) and colours (N, 3) each."""

    position: FloatArray
    direction: FloatArray
    color_left: FloatArray
    color_middle: FloatArray
    color_right: FloatArray


def _normal(rng: np.random.Generator, shape: tuple[int, ...], truncation: float) -> FloatArray:
    return np.clip(rng.standard_normal(shape), -truncation, truncation)


def _perpendicular_basis(v: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors (N, 3) perpendicular to unit v (N, 3) and to each other."""
    a = np.where(np.abs(v[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    e1 = np.cross(v, a)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(v, e1)


def position_sigmas(position: FloatArray, camera_position: FloatArray, optical_axis: FloatArray,
                    params: NoiseParams) -> tuple[FloatArray, FloatArray]:
    """(σ along the ray, σ across the ray) (N,) each [m] at world ``position`` (N, 3)."""
    ray = position - camera_position
    dist = np.linalg.norm(ray, axis=1)
    cos = np.clip(ray @ optical_axis / np.maximum(dist, 1e-12), -1.0, 1.0)
    z = dist * cos
    gain = 1.0 + params.eccentricity_gain * np.arccos(cos)
    ratio = np.maximum(z, 0.0) / params.reference_distance
    return params.depth_sigma * ratio**2 * gain, params.lateral_sigma * ratio * gain


def apply_noise(position: FloatArray, direction: FloatArray, colors: tuple[FloatArray, ...],
                camera_position: FloatArray, optical_axis: FloatArray, params: NoiseParams
                ) -> Noisy:
    """Perturb N primitives; deterministic for a given ``params.seed``."""
    rng = np.random.default_rng(params.seed)
    n = len(position)
    tr = params.truncation
    ray = position - camera_position
    ray /= np.maximum(np.linalg.norm(ray, axis=1, keepdims=True), 1e-12)
    e1, e2 = _perpendicular_basis(ray)
    s_ray, s_lat = position_sigmas(position, camera_position, optical_axis, params)
    g = _normal(rng, (n, 3), tr)
    moved = position + (g[:, :1] * s_ray[:, None] * ray + g[:, 1:2] * s_lat[:, None] * e1
                        + g[:, 2:3] * s_lat[:, None] * e2)
    angle = _normal(rng, (n,), tr) * params.direction_sigma
    phi = rng.uniform(0.0, 2 * np.pi, n)
    d1, d2 = _perpendicular_basis(direction)
    axis = np.cos(phi)[:, None] * d1 + np.sin(phi)[:, None] * d2
    tilted = np.cos(angle)[:, None] * direction + np.sin(angle)[:, None] * axis
    tilted /= np.linalg.norm(tilted, axis=1, keepdims=True)
    out = []
    for c in colors:
        noise = _normal(rng, c.shape, tr) * params.color_sigma
        out.append(np.clip(c + noise, 0.0, 1.0))
    return Noisy(moved, tilted, *out)
