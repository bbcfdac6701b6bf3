"""Synthetic primitive sets of known geometry (tests, benchmarks, documentation examples).

Each edge is sampled as one contour; the colour sides are assigned exactly as the file format
defines them (``color_left`` on the side s = normalize((C − X) × Θ)), with the face colour on the
side of the face and the background colour on the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.primitives import PrimitiveSet

FLOOR_GREY = (0.5, 0.5, 0.5)


@dataclass
class EdgeSceneBuilder:
    """Collects straight edges, each with the colour of the face beside it and of the background.

    Args:
        camera: (3,) camera centre C [m].
        spacing: distance between primitives along an edge [m].
    """

    camera: NDArray
    spacing: float = 0.005

    def __post_init__(self) -> None:
        self.camera = np.asarray(self.camera, dtype=float)
        self._pos: list[NDArray] = []
        self._dir: list[NDArray] = []
        self._left: list[NDArray] = []
        self._right: list[NDArray] = []
        self._contours: list[list[int]] = []

    def edge(self, a: NDArray, b: NDArray, face_point: NDArray, face_colour: tuple,
             background: tuple = FLOOR_GREY) -> list[int]:
        """Add the edge a→b as a contour; ``face_point`` is any point of the face beside it."""
        a, b, face_point = (np.asarray(v, dtype=float) for v in (a, b, face_point))
        length = float(np.linalg.norm(b - a))
        n = max(int(round(length / self.spacing)), 1)
        s = (np.arange(n) + 0.5) / n
        points = a + s[:, None] * (b - a)
        direction = np.broadcast_to((b - a) / length, points.shape)
        side = np.cross(self.camera - points, direction)
        face_left = np.einsum("ij,ij->i", side, face_point - points) > 0
        face, back = np.asarray(face_colour, float), np.asarray(background, float)
        start = sum(len(p) for p in self._pos)
        self._pos.append(points)
        self._dir.append(direction.copy())
        self._left.append(np.where(face_left[:, None], face, back))
        self._right.append(np.where(face_left[:, None], back, face))
        self._contours.append(list(range(start, start + n)))
        return self._contours[-1]

    def rectangle(self, centre: NDArray, size: tuple[float, float], yaw: float,
                  colour: tuple, background: tuple = FLOOR_GREY) -> None:
        """The four edges of a horizontal rectangle (a box top) [m, rad]."""
        centre = np.asarray(centre, dtype=float)
        c, s = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        hx, hy = size[0] / 2, size[1] / 2
        corners = [centre + R @ np.array(p) for p in
                   ((-hx, -hy, 0.0), (hx, -hy, 0.0), (hx, hy, 0.0), (-hx, hy, 0.0))]
        for k in range(4):
            self.edge(corners[k], corners[(k + 1) % 4], centre, colour, background)

    def build(self) -> PrimitiveSet:
        """The primitive set of every edge added so far."""
        if not self._pos:
            return PrimitiveSet.from_arrays(np.zeros((0, 3)), np.zeros((0, 3)), [], self.camera)
        return PrimitiveSet.from_arrays(
            np.concatenate(self._pos), np.concatenate(self._dir), self._contours, self.camera,
            color_left=np.concatenate(self._left), color_right=np.concatenate(self._right),
        )


def box_top(size: tuple[float, float] = (0.05, 0.05), height: float = 0.1,
            camera: tuple[float, float, float] = (0.02, 0.01, 1.0),
            colour: tuple = (0.8, 0.1, 0.1), spacing: float = 0.005) -> PrimitiveSet:
    """The top face of a box centred on the z axis, seen from ``camera`` [m]."""
    builder = EdgeSceneBuilder(np.asarray(camera), spacing)
    builder.rectangle(np.array([0.0, 0.0, height]), size, 0.0, colour)
    return builder.build()


def random_boxes(n_boxes: int, primitives_per_edge: int = 10, seed: int = 0,
                 camera: tuple[float, float, float] = (0.0, -0.6, 1.0)) -> PrimitiveSet:
    """``n_boxes`` box tops on a grid with random sizes, heights, yaws and colours (4 contours
    and 4·``primitives_per_edge`` primitives each) [m]."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n_boxes)))
    builder = EdgeSceneBuilder(np.asarray(camera))
    palette = [(0.8, 0.1, 0.1), (0.1, 0.3, 0.8), (0.9, 0.8, 0.1), (0.1, 0.6, 0.2)]
    for k in range(n_boxes):
        size = (float(rng.uniform(0.03, 0.09)), float(rng.uniform(0.03, 0.09)))
        builder.spacing = min(size) / primitives_per_edge
        centre = np.array([0.12 * (k % side), 0.12 * (k // side), rng.uniform(0.02, 0.15)])
        builder.rectangle(centre, size, float(rng.uniform(0, np.pi)),
                          palette[int(rng.integers(len(palette)))])
    prims = builder.build()
    # equal primitive counts per edge whatever the edge length: resample each contour
    return _resample(prims, primitives_per_edge)


def _resample(prims: PrimitiveSet, per_contour: int) -> PrimitiveSet:
    keep = [c[np.linspace(0, len(c) - 1, per_contour).round().astype(int)]
            if len(c) >= per_contour else c for c in prims.contours]
    index = np.concatenate(keep)
    remap = np.full(len(prims), -1)
    remap[index] = np.arange(len(index))
    return PrimitiveSet.from_arrays(
        prims.position[index], prims.direction[index], [remap[c] for c in keep],
        prims.camera_position, prims.color_left[index], prims.color_right[index],
    )
