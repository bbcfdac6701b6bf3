"""Small vectorised vector helpers that never produce NaN."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

EPS = 1e-12
"""Below this norm a vector counts as zero [same unit as the vector]."""


def norms(v: NDArray) -> NDArray[np.float64]:
    """Euclidean norms along the last axis."""
    return np.linalg.norm(v, axis=-1)


def normalize(v: NDArray, eps: float = EPS) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Unit vectors along the last axis and a mask of those that were long enough.

    Vectors shorter than ``eps`` come back as zeros with ``False`` in the mask.
    """
    v = np.asarray(v, dtype=float)
    n = norms(v)
    ok = n > eps
    out = np.zeros_like(v)
    np.divide(v, n[..., None], out=out, where=ok[..., None])
    return out, ok


def rowdot(a: NDArray, b: NDArray) -> NDArray[np.float64]:
    """Row-wise dot products of two (..., 3) arrays."""
    return np.einsum("...k,...k->...", a, b)


def frames(origin: NDArray, x: NDArray, y: NDArray, z: NDArray) -> NDArray[np.float64]:
    """(N, 4, 4) homogeneous frames from an origin and the three axis columns."""
    n = len(origin)
    T = np.zeros((n, 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3] = x, y, z, origin
    T[:, 3, 3] = 1.0
    return T
