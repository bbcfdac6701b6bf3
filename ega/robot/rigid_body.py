"""Mass properties of a body made of primitive pieces (used by the model generators)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray


class Piece(Protocol):
    """A primitive with a position in its body's frame, a volume and a central inertia."""

    @property
    def pos(self) -> tuple[float, float, float]: ...

    def volume(self) -> float:
        """[m³]"""
        ...

    def inertia(self, mass: float) -> NDArray[np.float64]:
        """(3, 3) inertia about the piece's own centre for ``mass`` [kg·m²]."""
        ...


def composite_inertial(pieces: Sequence[Piece], mass: float
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centre of mass [m] and (3, 3) inertia about it [kg·m²] of ``mass`` [kg] spread over the
    pieces by volume (uniform density), by the parallel-axis theorem."""
    vols = np.array([p.volume() for p in pieces])
    masses = mass * vols / vols.sum()
    pos = np.array([p.pos for p in pieces], dtype=float)
    com = masses @ pos / mass
    inertia = np.zeros((3, 3))
    for piece, m, p in zip(pieces, masses, pos, strict=True):
        d = p - com
        inertia += piece.inertia(m) + m * (d @ d * np.eye(3) - np.outer(d, d))
    return com, inertia
