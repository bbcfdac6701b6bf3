"""Colours on either side of a projected edge, measured in an image.

For a primitive at X with direction Θ the left side is s = normalize((C − X) × Θ) (the
definition in :mod:`ega.primitives`). Its image direction at the projection x is the derivative
of the projection along s; ``color_left`` is the mean of a (2r+1)² pixel patch centred at
x + offset·ŝ₂d, ``color_right`` at x − offset·ŝ₂d, ``color_middle`` at x itself (nearest
pixels, clipped to the image).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.api import texture_mean

FloatArray = NDArray[np.float64]
DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0], dtype=np.float32)


def patch_mean(image: FloatArray, centres: FloatArray, radius: int) -> FloatArray:
    """(N, 3) mean colour of square patches of half-size ``radius`` [px] around ``centres``
    (N, 2) (u, v) [px] in ``image`` (H, W, 3)."""
    h, w = image.shape[:2]
    r = np.arange(-radius, radius + 1)
    du, dv = (a.reshape(-1) for a in np.meshgrid(r, r))
    ui = np.clip(np.rint(centres[:, 0]).astype(np.int64)[:, None] + du, 0, w - 1)
    vi = np.clip(np.rint(centres[:, 1]).astype(np.int64)[:, None] + dv, 0, h - 1)
    return image[vi, ui].mean(axis=1)


def side_colours(image: FloatArray, uv: FloatArray, side_2d: FloatArray, offset: float,
                 radius: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(left, middle, right) colours (N, 3) around pixels ``uv`` (N, 2), left along the unit
    image direction ``side_2d`` (N, 2) of s; ``offset`` [px], ``radius`` [px]."""
    left = patch_mean(image, uv + offset * side_2d, radius)
    right = patch_mean(image, uv - offset * side_2d, radius)
    middle = patch_mean(image, uv, radius)
    return left, middle, right


def geom_rgba(model: mujoco.MjModel) -> FloatArray:
    """(ngeom, 4) RGBA of every geom before its texture: the geom's rgba, or its material's
    when the geom has a material and the default rgba (MuJoCo's rule)."""
    rgba = np.array(model.geom_rgba, dtype=float)
    matid = np.asarray(model.geom_matid)
    default = np.all(np.isclose(model.geom_rgba, DEFAULT_RGBA), axis=1)
    use_mat = (matid >= 0) & default
    if use_mat.any():
        rgba[use_mat] = model.mat_rgba[matid[use_mat]]
    return rgba


def geom_colours(model: mujoco.MjModel) -> FloatArray:
    """(ngeom, 4) RGBA of every geom as rendered without lighting: :func:`geom_rgba` times the
    mean of the material's texture (the grain of :mod:`ega.sim.textures`)."""
    rgba = geom_rgba(model)
    matid = np.asarray(model.geom_matid)
    textured = np.flatnonzero(matid >= 0)
    means = {m: texture_mean(model, int(g))  # one per material, not per geom
             for m, g in zip(matid[textured], textured, strict=True)}
    for g in textured:
        rgba[g, :3] *= means[matid[g]]
    return rgba


def model_colour_image(model: mujoco.MjModel, segmentation: NDArray,
                       background: tuple[float, float, float]) -> FloatArray:
    """(H, W, 3) unshaded colour image: each pixel the RGB of the geom it shows."""
    table = np.vstack([geom_colours(model)[:, :3], np.asarray(background, float)[None]])
    seg = np.asarray(segmentation)
    return table[np.where(seg >= 0, seg, len(table) - 1)]
