"""The common plane of two parent primitives (paper §4.1, eq. 1; DESIGN §5.2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.geometry.vectors import normalize, rowdot
from ega.primitives import PrimitiveSet


@dataclass(frozen=True, eq=False)
class CommonPlanes:
    """Vectorised over K parent pairs (i, j) that span a plane.

    Attributes:
        i, j: (K,) parent primitive indices.
        pair_index: (K,) position of each kept pair in the input of :func:`common_planes`.
        point: (K, 3) P_p = (X_i + X_j)/2 [m].
        normal: (K, 3) n_p, unit, facing the camera: n_p·(P_p − C) < 0.
        direction: (K, 3) D = V_ij/d_p, unit, from X_i to X_j.
        distance: (K,) d_p = |V_ij| [m].
        theta_i, theta_j: (K, 3) the parents' orientations, Θ_j flipped so that
            (Θ_i × D)·(Θ_j × D) ≥ 0.
    """

    i: NDArray[np.int64]
    j: NDArray[np.int64]
    pair_index: NDArray[np.int64]
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    direction: NDArray[np.float64]
    distance: NDArray[np.float64]
    theta_i: NDArray[np.float64]
    theta_j: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.i)


def common_planes(prims: PrimitiveSet, i: NDArray, j: NDArray) -> CommonPlanes:
    """Common planes of the pairs (i, j); pairs without a plane (coincident positions, both
    orientations parallel to the connecting line, or cancelling normals) are dropped."""
    i = np.asarray(i, dtype=np.int64).reshape(-1)
    j = np.asarray(j, dtype=np.int64).reshape(-1)
    v = prims.position[j] - prims.position[i]
    d_p = np.linalg.norm(v, axis=1)
    D, ok = normalize(v, eps=1e-9)
    ti = prims.direction[i]
    tj = prims.direction[j]
    ni = np.cross(ti, D)
    nj = np.cross(tj, D)
    flip = rowdot(ni, nj) < 0
    tj = np.where(flip[:, None], -tj, tj)
    nj = np.where(flip[:, None], -nj, nj)
    n, ok_n = normalize(ni + nj, eps=1e-9)
    ok &= ok_n
    P = 0.5 * (prims.position[i] + prims.position[j])
    towards_camera = rowdot(n, P - prims.camera_position) < 0
    n = np.where(towards_camera[:, None], n, -n)
    return CommonPlanes(
        i=i[ok], j=j[ok], pair_index=np.flatnonzero(ok), point=P[ok], normal=n[ok],
        direction=D[ok], distance=d_p[ok], theta_i=ti[ok], theta_j=tj[ok],
    )
