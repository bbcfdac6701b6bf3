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


def colour_distance(a: NDArray, b: NDArray) -> NDArray[np.float64]:
    """d_c: Euclidean RGB distance divided by √3, in [0, 1] for colours in [0, 1]."""
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1) / SQRT3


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


def coc(prims: PrimitiveSet, i: NDArray, j: NDArray) -> NDArray[np.float64]:
    """coc(π_i, π_j) = 1 − d_c(c_i, c_j), c_k the colour of the side of π_k facing the other."""
    return 1.0 - colour_distance(facing_colours(prims, i, j), facing_colours(prims, j, i))
