"""Primitive relations (paper §3.3): co-planarity ``cop`` and co-colourity ``coc``.

Every function is vectorised over pairs: ``i`` and ``j`` are equal-length index arrays into one
:class:`~ega.primitives.PrimitiveSet`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ega.geometry.vectors import normalize, rowdot
from ega.primitives import PrimitiveSet

SQRT3 = float(np.sqrt(3.0))


COLOUR_MODELS = {
    "rgb": "the paper's: Euclidean RGB distance / √3",
    "shading": "shading-invariant: chromaticity distance (brightness ratio up to "
               "MAX_SHADING), RGB for dark colours",
}
"""How :func:`colour_distance` compares two colours (``RelationParams.colour_model``)."""
MAX_SHADING = 4.0
"""``shading``: two colours whose brightness (R + G + B) differs by more than this factor are
not alike (a lit and a shaded side of one surface differ by less)."""
DARK = 0.15
"""``shading``: below this brightness (R + G + B) the chromaticity is noise; RGB is used."""
CHROMA_SCALE = 2.0 / float(np.sqrt(2.0))
"""``shading``: chromaticity distance (at most √2 between pure primaries) times this, clipped
to [0, 1], so that a given d_c means about as different a hue as in ``rgb``."""


def colour_distance(a: NDArray, b: NDArray, model: str = "rgb") -> NDArray[np.float64]:
    """d_c in [0, 1] for colours in [0, 1] (see :data:`COLOUR_MODELS`).

    ``rgb``: Euclidean RGB distance divided by √3 (DESIGN §5.1). ``shading``: the distance
    between the chromaticities c / (R + G + B), so the lit and the shaded side of one
    curved surface (the same hue, a different brightness) are alike; brightness ratios beyond
    :data:`MAX_SHADING` give 1, colours darker than :data:`DARK` fall back to ``rgb``.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    rgb = np.linalg.norm(a - b, axis=-1) / SQRT3
    if model == "rgb":
        return rgb
    if model != "shading":
        raise ValueError(f"colour model {model!r}: expected one of {sorted(COLOUR_MODELS)}")
    sa, sb = a.sum(axis=-1), b.sum(axis=-1)
    lo, hi = np.minimum(sa, sb), np.maximum(sa, sb)
    dark = lo < DARK
    safe_a, safe_b = np.maximum(sa, 1e-9)[..., None], np.maximum(sb, 1e-9)[..., None]
    chroma = np.minimum(CHROMA_SCALE * np.linalg.norm(a / safe_a - b / safe_b, axis=-1), 1.0)
    out = np.where(dark, rgb, chroma)
    return np.where(~dark & (hi > MAX_SHADING * lo), 1.0, out)


def cop(
    prims: PrimitiveSet, i: NDArray, j: NDArray
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """cop(Π_i, Π_j) = n̂_j · n̂_i with n̂_k = normalize(Θ_k × V_ij), V_ij = X_j − X_i.

    Returns the values (signed: Θ is axial, compare ``abs`` against cos β_max) and a mask that is
    ``False`` for degenerate pairs (Θ_i or Θ_j parallel to V_ij, or coincident positions), which
    carry no plane; their value is 0.
    """
    v = prims.position[j] - prims.position[i]
    ni, ok_i = normalize(np.cross(prims.direction[i], v), eps=1e-9)
    nj, ok_j = normalize(np.cross(prims.direction[j], v), eps=1e-9)
    ok = ok_i & ok_j
    return np.where(ok, rowdot(ni, nj), 0.0), ok


def coplanarity_angle(value: NDArray) -> NDArray[np.float64]:
    """β = arccos |cop| [rad]: the angle between the two primitives' planes (axial, in [0, π/2])."""
    return np.arccos(np.clip(np.abs(np.asarray(value, dtype=float)), 0.0, 1.0))


def coplanarity_sigma(
    prims: PrimitiveSet, i: NDArray, j: NDArray, min_sin: float = 1e-3
) -> NDArray[np.float64] | None:
    """First-order 1-σ of β(Π_i, Π_j) [rad] from the primitives' sigmas; ``None`` without
    ``direction_sigma``.

    With α_k the angle between Θ_k and V_ij (d = |V_ij|): tilting Θ_k out of its plane by ε
    tilts n̂_k by ε / sin α_k; moving X_j − X_i out of the plane by δ changes β by
    δ·|cot α_i − cot α_j| / d (zero for parallel edges, whose two planes always coincide). So

        σ_β² = (σ_Θ,i / sin α_i)² + (σ_Θ,j / sin α_j)² + (σ_X,i² + σ_X,j²)(cot α_i − cot α_j)² / d²

    (position terms only when ``position_sigma`` is given). ``sin α`` is floored at ``min_sin``
    (degenerate pairs are masked by :func:`cop` anyway).
    """
    if prims.direction_sigma is None:
        return None
    v = prims.position[j] - prims.position[i]
    d = np.linalg.norm(v, axis=1)
    vhat = v / np.maximum(d, 1e-12)[:, None]
    cos_i = np.clip(np.abs(rowdot(prims.direction[i], vhat)), 0.0, 1.0)
    cos_j = np.clip(np.abs(rowdot(prims.direction[j], vhat)), 0.0, 1.0)
    sin_i = np.maximum(np.sqrt(1.0 - cos_i**2), min_sin)
    sin_j = np.maximum(np.sqrt(1.0 - cos_j**2), min_sin)
    sd = prims.direction_sigma
    var = (sd[i] / sin_i) ** 2 + (sd[j] / sin_j) ** 2
    if prims.position_sigma is not None:
        sp = prims.position_sigma
        # cot of the axial angles; the sign of Θ does not matter for parallel-edge cancellation
        # once both are measured against the same V: use the signed cosines
        ci = rowdot(prims.direction[i], vhat)
        cj = rowdot(prims.direction[j], vhat)
        ni = np.cross(prims.direction[i], vhat)
        nj = np.cross(prims.direction[j], vhat)
        same = rowdot(ni, nj) >= 0  # orient Θ_j like Θ_i (as eq. 1 does)
        cj = np.where(same, cj, -cj)
        cot_diff = ci / sin_i - cj / sin_j
        var = var + (sp[i] ** 2 + sp[j] ** 2) * cot_diff**2 / np.maximum(d, 1e-12) ** 2
    return np.sqrt(var)


def coplanar(
    prims: PrimitiveSet, i: NDArray, j: NDArray, max_angle: float, sigma_factor: float,
    max_angle_uncertain: float,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Co-planarity test of the pairs (i, j): (co-planar, non-degenerate) masks.

    Without ``direction_sigma``: β < ``max_angle`` (|cop| ≥ cos β_max). With it, the
    uncertainty-aware rule of notes §10.1: β < max(β_max, min(k·σ_β, β_cap)), k =
    ``sigma_factor``, β_cap = ``max_angle_uncertain`` [rad], σ_β from :func:`coplanarity_sigma`.
    """
    value, ok = cop(prims, i, j)
    sigma = coplanarity_sigma(prims, i, j)
    if sigma is None:
        return ok & (np.abs(value) >= np.cos(max_angle)), ok
    limit = np.maximum(max_angle, np.minimum(sigma_factor * sigma, max_angle_uncertain))
    return ok & (coplanarity_angle(value) <= limit), ok


def facing_colours(prims: PrimitiveSet, i: NDArray, j: NDArray) -> NDArray[np.float64]:
    """Colour of the side of Π_i that faces Π_j: ``color_left`` when s_i·(X_j − X_i) > 0.

    s_i = normalize((C − X_i) × Θ_i) is the colour-side normal of the file format. Because s_i is
    perpendicular to the camera ray, the sign test equals the side test on the 2D projections in
    the left image (the plane through C and the edge line separates the two image half-planes).
    """
    s = prims.side_normals()[i]
    v = prims.position[j] - prims.position[i]
    left = rowdot(s, v) > 0
    return np.where(left[:, None], prims.color_left[i], prims.color_right[i])


def coc(prims: PrimitiveSet, i: NDArray, j: NDArray, model: str = "rgb"
        ) -> NDArray[np.float64]:
    """coc(π_i, π_j) = 1 − d_c(c_i, c_j), c_k the colour of the side of π_k facing the other
    (d_c by :func:`colour_distance` in ``model``)."""
    return 1.0 - colour_distance(facing_colours(prims, i, j), facing_colours(prims, j, i),
                                 model)
