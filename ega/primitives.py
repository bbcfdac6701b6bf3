"""The primitive set: sparse 3D edge primitives Π = (X, Θ, Φ, C_l, C_m, C_r) and their contours.

Colour sides (one definition for every producer and consumer): ``color_left`` is the colour on
the side s = normalize((C − X) × Θ), C the camera centre, X the primitive's position and Θ its
stored direction; ``color_right`` is the colour on the side −s. Walking along Θ as the camera sees
it, s points to the left. Flipping Θ swaps the two sides.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ega.surfaces import SeenSurface

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class PrimitiveSet:
    """N primitives in the world frame, grouped into contours (index arrays, in edge order).

    Attributes:
        position: (N, 3) X [m], world frame.
        direction: (N, 3) Θ, unit length (axial: Θ ≡ −Θ for geometry; its sign fixes the sides).
        phase: (N,) Φ [rad].
        color_left, color_middle, color_right: (N, 3) RGB in [0, 1].
        contours: tuple of (K_i,) index arrays into the primitives, in order along the edge.
        camera_position: (3,) C [m], the (left) camera centre the colour sides refer to.
        pixel: (N, 2) (u, v) [px] of the left-image source, NaN where unknown.
        direction_sigma: optional (N,) 1-σ angular uncertainty of Θ [rad] (a backend's
            estimate, e.g. the largest standard deviation of its Θ covariance); ``None`` when
            the backend gives none. Used by the uncertainty-aware co-planarity rule.
        position_sigma: optional (N,) 1-σ uncertainty of X along its worst axis [m]; ``None``
            when unknown.
        surface: optional :class:`~ega.surfaces.SeenSurface`, what the backend saw of the
            surfaces (a depth image of the left camera) for the planning world.
    """

    position: FloatArray
    direction: FloatArray
    phase: FloatArray
    color_left: FloatArray
    color_middle: FloatArray
    color_right: FloatArray
    contours: tuple[IntArray, ...]
    camera_position: FloatArray
    pixel: FloatArray | None = None
    direction_sigma: FloatArray | None = None
    position_sigma: FloatArray | None = None
    surface: SeenSurface | None = None

    def __post_init__(self) -> None:
        n = len(self.position)
        pixel = np.full((n, 2), np.nan) if self.pixel is None else self.pixel
        object.__setattr__(self, "pixel", np.asarray(pixel, dtype=float).reshape(n, 2))
        for name in ("direction_sigma", "position_sigma"):
            value = getattr(self, name)
            if value is not None:
                value = np.asarray(value, dtype=float).reshape(n)
                if not np.all(np.isfinite(value) & (value >= 0)):
                    raise ValueError(f"{name} must be finite and non-negative")
                object.__setattr__(self, name, value)
        for name, shape in (
            ("position", (n, 3)),
            ("direction", (n, 3)),
            ("phase", (n,)),
            ("color_left", (n, 3)),
            ("color_middle", (n, 3)),
            ("color_right", (n, 3)),
            ("camera_position", (3,)),
        ):
            value = np.asarray(getattr(self, name), dtype=float).reshape(shape)
            object.__setattr__(self, name, value)
        contours = tuple(np.asarray(c, dtype=np.int64).reshape(-1) for c in self.contours)
        for k, c in enumerate(contours):
            if len(c) and (c.min() < 0 or c.max() >= n):
                raise IndexError(f"contour {k} indexes a primitive outside 0..{n - 1}")
        object.__setattr__(self, "contours", contours)

    def __len__(self) -> int:
        return len(self.position)

    @property
    def contour_count(self) -> int:
        """Number of contours."""
        return len(self.contours)

    @classmethod
    def from_arrays(
        cls,
        position: NDArray,
        direction: NDArray,
        contours: Sequence[Sequence[int] | NDArray],
        camera_position: NDArray,
        color_left: NDArray | None = None,
        color_right: NDArray | None = None,
        color_middle: NDArray | None = None,
        phase: NDArray | None = None,
        pixel: NDArray | None = None,
        direction_sigma: NDArray | None = None,
        position_sigma: NDArray | None = None,
    ) -> PrimitiveSet:
        """Build a set, normalising directions; missing colours are mid-grey, phase 0;
        sigmas [rad], [m] optional."""
        position = np.asarray(position, dtype=float).reshape(-1, 3)
        n = len(position)
        direction = np.asarray(direction, dtype=float).reshape(n, 3)
        norms = np.linalg.norm(direction, axis=1, keepdims=True)
        if np.any(norms <= 0) or not np.all(np.isfinite(norms)):
            raise ValueError("every direction must be a finite, non-zero vector")
        grey = np.full((n, 3), 0.5)
        left = grey if color_left is None else color_left
        return cls(
            position=position,
            direction=direction / norms,
            phase=np.zeros(n) if phase is None else phase,
            color_left=left,
            color_middle=left if color_middle is None else color_middle,
            color_right=left if color_right is None else color_right,
            contours=tuple(np.asarray(c, dtype=np.int64) for c in contours),
            camera_position=np.asarray(camera_position, dtype=float),
            pixel=pixel,
            direction_sigma=direction_sigma,
            position_sigma=position_sigma,
        )

    def side_normals(self) -> FloatArray:
        """(N, 3) unit s = normalize((C − X) × Θ), the direction of ``color_left``.

        Zero where the camera ray is parallel to the edge (no side is visible).
        """
        s = np.cross(self.camera_position - self.position, self.direction)
        norm = np.linalg.norm(s, axis=1, keepdims=True)
        return np.divide(s, norm, out=np.zeros_like(s), where=norm > 1e-12)

    def transformed(self, T: NDArray) -> PrimitiveSet:
        """The same set moved by the rigid motion ``T`` (4×4); colour sides and the (rotation
        invariant) sigmas are preserved."""
        T = np.asarray(T, dtype=float)
        R, t = T[:3, :3], T[:3, 3]
        return PrimitiveSet(
            position=self.position @ R.T + t,
            direction=self.direction @ R.T,
            phase=self.phase,
            color_left=self.color_left,
            color_middle=self.color_middle,
            color_right=self.color_right,
            contours=self.contours,
            camera_position=R @ self.camera_position + t,
            pixel=self.pixel,
            direction_sigma=self.direction_sigma,
            position_sigma=self.position_sigma,
            surface=None if self.surface is None else self.surface.moved(T),
        )

    def with_surface(self, surface: SeenSurface | None) -> PrimitiveSet:
        """The same primitives with ``surface`` attached."""
        return replace(self, surface=surface)
