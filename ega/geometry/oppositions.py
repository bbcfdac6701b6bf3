"""Elementary grasping actions as oppositions of two virtual fingers (paper §4.1; DESIGN §5.3).

An opposition is a TCP frame (Z along the fingers into the object, X the line between the
virtual fingers, Y = Z × X), an initial aperture and a sense (close, or open for EGA 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.geometry.params import EgaParams
from ega.geometry.plane import CommonPlanes
from ega.geometry.vectors import frames, normalize, rowdot

CLOSE, OPEN = 1, -1
"""Values of :attr:`Oppositions.sense`: fingers close onto the object, or open inside it."""

SENSE_NAMES = {CLOSE: "close", OPEN: "open"}


@dataclass(frozen=True, eq=False)
class Oppositions:
    """N oppositions (grasp hypotheses), vectorised.

    Attributes:
        tcp: (N, 4, 4) T_world_tcp, right-handed and orthonormal [m].
        aperture: (N,) initial distance between the virtual fingers [m].
        sense: (N,) :data:`CLOSE` or :data:`OPEN`.
        ega: (N,) EGA type 1–4.
        parents: (N, 2) parent primitive indices; for EGA 3 and 4 the first is the primitive
            the grasp is centred on.
        contours: (N, 2) the parents' contour indices, in the same order.
        normal: (N, 3) n_p of the common plane the opposition came from.
        parent_distance: (N,) d_p [m].
        source: (N,) index of the core opposition an embodiment's grasp was realised from
            (the identity for the core's own oppositions).
    """

    tcp: NDArray[np.float64]
    aperture: NDArray[np.float64]
    sense: NDArray[np.int8]
    ega: NDArray[np.int8]
    parents: NDArray[np.int64]
    contours: NDArray[np.int64]
    normal: NDArray[np.float64]
    parent_distance: NDArray[np.float64]
    source: NDArray[np.int64]

    def __len__(self) -> int:
        return len(self.ega)

    def take(self, index: NDArray) -> Oppositions:
        """The subset (or reordering) selected by an index or boolean array."""
        return Oppositions(**{k: v[index] for k, v in self.__dict__.items()})

    @property
    def position(self) -> NDArray[np.float64]:
        """(N, 3) P_TCP [m]."""
        return self.tcp[:, :3, 3]

    @property
    def approach(self) -> NDArray[np.float64]:
        """(N, 3) Z_TCP, the approach direction."""
        return self.tcp[:, :3, 2]

    @classmethod
    def empty(cls) -> Oppositions:
        """No oppositions."""
        return concatenate([])

    def transformed(self, T: NDArray) -> Oppositions:
        """The same oppositions moved by the rigid motion ``T`` (4×4)."""
        T = np.asarray(T, dtype=float)
        return Oppositions(
            **{
                **self.__dict__,
                "tcp": T @ self.tcp,
                "normal": self.normal @ T[:3, :3].T,
            }
        )


def concatenate(parts: list[Oppositions]) -> Oppositions:
    """Oppositions of several sets, in order."""
    if not parts:
        z = np.zeros
        return Oppositions(
            tcp=z((0, 4, 4)), aperture=z(0), sense=z(0, np.int8), ega=z(0, np.int8),
            parents=z((0, 2), np.int64), contours=z((0, 2), np.int64), normal=z((0, 3)),
            parent_distance=z(0), source=z(0, np.int64),
        )
    return Oppositions(
        **{k: np.concatenate([p.__dict__[k] for p in parts]) for k in parts[0].__dict__}
    )


def _build(
    planes: CommonPlanes,
    mask: NDArray[np.bool_],
    origin: NDArray,
    x: NDArray,
    y: NDArray,
    z: NDArray,
    aperture: NDArray | float,
    sense: int,
    ega: int,
    parents: NDArray,
    contours: NDArray,
) -> Oppositions:
    n = int(mask.sum())
    return Oppositions(
        tcp=frames(origin[mask], x[mask], y[mask], z[mask]),
        aperture=np.broadcast_to(np.asarray(aperture, dtype=float), mask.shape)[mask].copy(),
        sense=np.full(n, sense, dtype=np.int8),
        ega=np.full(n, ega, dtype=np.int8),
        parents=parents[mask],
        contours=contours[mask],
        normal=planes.normal[mask],
        parent_distance=planes.distance[mask],
        source=np.zeros(n, dtype=np.int64),
    )


ROLL_MIN_ANGLE = np.radians(10.0)
"""A rolled EGA 1 is made only when it approaches at least this much more steeply than the
paper's (otherwise it is the same grasp)."""
ROLL_MIN_VERTICAL = 0.5
"""... and when its approach leans at most 60° from straight down (cos)."""


def rolled_frames(z_down: NDArray, y: NDArray
                  ) -> tuple[NDArray, NDArray, NDArray, NDArray[np.bool_]]:
    """X, Y, Z of the paper's EGA 1 (Z_TCP ``z_down`` = −n_p, Y_TCP ``y`` along the edges)
    rolled about Y so that Z_TCP points as far down (−Z_W) as that allows, and (K,) where this
    differs from the paper's by at least :data:`ROLL_MIN_ANGLE` and leans at most 60°."""
    g = np.array([0.0, 0.0, -1.0])
    z, ok = normalize(g - (y @ g)[:, None] * y, eps=1e-6)
    x = np.cross(y, z)
    steeper = np.arccos(np.clip(rowdot(z, z_down), -1.0, 1.0)) >= ROLL_MIN_ANGLE
    return x, y, z, ok & steeper & (z @ g >= ROLL_MIN_VERTICAL)


def elementary_grasps(
    planes: CommonPlanes,
    X: NDArray,
    pair_contours: NDArray,
    params: EgaParams,
    round_pairs: NDArray[np.bool_] | None = None,
) -> Oppositions:
    """EGA 1–4 of every common plane, in the order EGA 1, 2, 3, 4.

    Args:
        planes: common planes of K parent pairs.
        X: (N, 3) positions of all primitives [m] (to place EGA 3/4 on a parent).
        pair_contours: (K, 2) the contours of parents i and j.
        params: apertures, constraint (3), which types to make.
        round_pairs: (K,) the pair lies on a round body (its EGA 1 is also rolled,
            :attr:`~ega.geometry.params.EgaParams.roll_round`); None: none is.
    """
    n_p, D, d_p = planes.normal, planes.direction, planes.distance
    ij = np.stack([planes.i, planes.j], axis=1)
    out: list[Oppositions] = []
    z_down = -n_p
    y_12 = np.cross(z_down, D)
    opposite = (np.abs(rowdot(planes.theta_i, D)) < params.orthogonality_max) & (
        np.abs(rowdot(planes.theta_j, D)) < params.orthogonality_max
    )
    if 1 in params.ega_types:
        fits = opposite & (d_p < params.max_aperture) & (
            d_p + params.encompass_min_clearance <= params.max_aperture)
        d = np.minimum(d_p + params.encompass_clearance, params.max_aperture)
        # the paper's upright EGA 1 first, then leaned about X = D, then each drawn back
        # along its own Z (shallower): a stable ranking keeps the deeper one first on a tie
        lifts = params.encompass_lifts if params.grasp_depth > 0 else ()
        for lift in (0.0, *lifts):
            for tilt in (0.0, *params.encompass_tilts):
                z = np.cos(tilt) * z_down + np.sin(tilt) * y_12
                origin = planes.point - (lift * params.grasp_depth) * z
                out.append(_build(planes, fits, origin, D, np.cross(z, D), z, d, CLOSE, 1, ij,
                                  pair_contours))
        if params.roll_round and round_pairs is not None:
            # on a round cross-section every diameter opposes: the same centre and aperture,
            # closing across the edges from as far above as a roll about them allows
            rx, ry, rz, steeper = rolled_frames(z_down, y_12)
            rolled = fits & steeper & np.asarray(round_pairs, dtype=bool)
            for lift in (0.0, *lifts):
                origin = planes.point - (lift * params.grasp_depth) * rz
                out.append(_build(planes, rolled, origin, rx, ry, rz, d, CLOSE, 1, ij,
                                  pair_contours))
    if 2 in params.ega_types:
        fits = opposite & (d_p <= params.max_aperture)
        out.append(
            _build(planes, fits, planes.point, D, y_12, z_down, 0.0, OPEN, 2, ij, pair_contours)
        )
    for ega in (3, 4):
        if ega not in params.ega_types:
            continue
        for k, (theta, here, there) in enumerate(
            ((planes.theta_i, planes.i, planes.j), (planes.theta_j, planes.j, planes.i))
        ):
            t, ok = normalize(theta - rowdot(theta, n_p)[:, None] * n_p, eps=1e-9)
            towards_other = X[there] - X[here]
            order = ij if k == 0 else ij[:, ::-1]
            cont = pair_contours if k == 0 else pair_contours[:, ::-1]
            if ega == 3:  # Z = −n_p, Y = ±t, X = Y × Z pointing to the other parent
                x = np.cross(t, z_down)
                sign = np.where(rowdot(x, towards_other) < 0, -1.0, 1.0)[:, None]
                y, x, z = t * sign, x * sign, z_down
            else:  # X = n_p, Y = ±t, Z = X × Y pointing to the other parent
                z = np.cross(n_p, t)
                sign = np.where(rowdot(z, towards_other) < 0, -1.0, 1.0)[:, None]
                x, y, z = n_p, t * sign, z * sign
            out.append(
                _build(planes, ok, X[here], x, y, z, params.pinch_aperture, CLOSE, ega, order,
                       cont)
            )
    result = concatenate(out)
    return Oppositions(**{**result.__dict__, "source": np.arange(len(result), dtype=np.int64)})
