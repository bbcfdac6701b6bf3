"""The planning world's occupancy: a voxel map of a region built from what the camera sees.

Every voxel of the region (edge ``resolution``) is, as seen from the camera
(docs/planning-world.md):

- ``SURFACE`` — a measured surface point lies in it;
- ``EDGE`` — a reconstructed edge primitive lies in it (kept even where no depth was measured);
- ``FACE`` — on a face inferred from a closed loop of co-planar contours
  (:mod:`ega.geometry.faces`), where the camera did not see through it (measured depth wins);
- ``HIDDEN`` — behind a measured surface along the camera ray, by at most ``hidden_depth``: the
  solid just behind what is seen (objects have a thickness). Not free for fingers;
- ``FREE`` — in front of the measured surface at its pixel (the ray passed through it);
- ``UNKNOWN`` — deeper behind a surface than ``hidden_depth``, or at a pixel where nothing was
  measured. Treated as free: one view cannot say more, and fingers must go somewhere;
- ``SUPPORT`` — inside a known support (floor, table) or within ``support_margin`` above its
  top, where a surface cannot be told from a thin object's bottom. Not free for fingers, but not
  in the octree either: the support is already in the planning world as a box.

Pure numpy; the collision checks use :meth:`OccupancyMap.occupied_centres` as a coal octree
(:mod:`ega.robot.collision`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.surfaces import SeenSurface

FREE, SURFACE, EDGE, HIDDEN, UNKNOWN, SUPPORT, FACE = 0, 1, 2, 3, 4, 5, 6
STATE_NAMES = {FREE: "free", SURFACE: "surface", EDGE: "edge", HIDDEN: "hidden",
               UNKNOWN: "unknown", SUPPORT: "support", FACE: "face"}
OCCUPIED = np.array([SURFACE, EDGE, HIDDEN, SUPPORT, FACE], dtype=np.uint8)
"""The states that are not free for fingers."""
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class OccupancyParams:
    """Settings of the occupancy map (docs/planning-world.md)."""

    resolution: float = 0.005
    """Voxel edge [m]; the coal octree uses the same cells."""
    hidden_depth: float = 0.01
    """Thickness of the not-free band behind every seen surface, along the camera ray [m]
    (0: only the seen surfaces; ``inf``: all hidden space). 1 cm: pile rounds gave the same
    GSR with 0 and 1 cm and fewer attempts with 2 cm (fingers beside a box's far face lie in
    its shadow)."""
    margin: float = 0.08
    """The map covers the region of interest grown by this in x and y, and up to this above
    it [m], so a hand working at the region's border sees the objects beside it."""
    support_margin: float = 0.006
    """Surface points this close above a known support's top are the support [m]."""
    contact_radius: float = 0.006
    """Occupied cells this close to a grasp's own contact edges do not reject it [m]. Below
    EGA 1's clearance (the fingers open 1 cm beyond each edge), so what lies under a finger
    that stands off its edge counts: with 1 cm the inner finger of an EGA 1 across a plate's
    rim went down onto the plate's floor, 6 mm below the rim (11 of 13 collisions in
    complex-1…5); with 6 mm, 0 of 37 (and seed-3 piles: DR 52 % both, GSR 93 → 96 %)."""
    max_voxels: int = 4_000_000
    """Refuse a region with more voxels than this (memory: one byte each)."""
    infer_faces: bool = False
    """Mark the faces bounded by closed co-planar contour loops (:mod:`ega.geometry.faces`). Off by
    default: on the stereo backend they added 0.0 % of the exact map's surface voxels beyond
    what the dense depth (with its row-gap fill) and the edges already cover, for 0.04 s a
    capture (``benchmarks/bench_surfaces.py``; docs/planning-world.md)."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.resolution) and 0.001 <= self.resolution <= 0.05):
            raise ValueError(f"occupancy resolution must be in [0.001, 0.05] m, got "
                             f"{self.resolution}")
        if not self.hidden_depth >= 0 or not self.contact_radius >= 0 or not self.margin >= 0:
            raise ValueError("hidden_depth, contact_radius and margin must be non-negative")


@dataclass(frozen=True)
class Support:
    """A known support box (floor slab, table) [m], world frame, axis-aligned."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]


class OccupancyMap:
    """Voxel states of a box region (see the module docstring).

    Args:
        lower, upper: (3,) corners of the region [m].
        resolution: voxel edge [m].
        state: (nx, ny, nz) uint8 voxel states.
    """

    def __init__(self, lower: ArrayLike, resolution: float, state: NDArray[np.uint8],
                 surface_points: ArrayLike | None = None) -> None:
        self.lower = np.asarray(lower, dtype=float).reshape(3)
        self.resolution = float(resolution)
        self.state = np.asarray(state, dtype=np.uint8)
        self.surface_points = (np.zeros((0, 3)) if surface_points is None
                               else np.asarray(surface_points, dtype=float).reshape(-1, 3))
        """(P, 3) the measured surface points behind the ``SURFACE`` voxels, off the supports
        [m], as sampled for the map (every few pixels: a median 3.9 mm apart on a pile from
        the rx60 rig), not snapped to voxels, for :func:`ega.robot.clearance.jaws_clear`."""

    @property
    def shape(self) -> tuple[int, int, int]:
        """Voxels along x, y, z."""
        return tuple(int(s) for s in self.state.shape)  # type: ignore[return-value]

    @property
    def upper(self) -> FloatArray:
        """(3,) upper corner of the region [m]."""
        return self.lower + self.resolution * np.asarray(self.shape, dtype=float)

    def index(self, points: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """(N, 3) voxel indices of world ``points`` and which lie inside the region."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        with np.errstate(invalid="ignore"):
            ijk = np.floor((p - self.lower) / self.resolution)
        inside = np.all((ijk >= 0) & (ijk < np.asarray(self.shape)), axis=1)
        return np.where(inside[:, None], ijk, 0).astype(np.int64), inside

    def state_at(self, points: ArrayLike) -> NDArray[np.uint8]:
        """(N,) state of the voxel holding each point; ``UNKNOWN`` outside the region."""
        ijk, inside = self.index(points)
        out = np.full(len(ijk), UNKNOWN, dtype=np.uint8)
        out[inside] = self.state[ijk[inside, 0], ijk[inside, 1], ijk[inside, 2]]
        return out

    def occupied_at(self, points: ArrayLike) -> NDArray[np.bool_]:
        """(N,) the point's voxel is not free for fingers (surface, edge, hidden or support)."""
        return np.isin(self.state_at(points), OCCUPIED)

    def centres(self, *states: int) -> FloatArray:
        """(M, 3) centres of the voxels in any of ``states`` [m]."""
        mask = np.isin(self.state, np.asarray(states, dtype=np.uint8))
        return self.lower + (np.argwhere(mask) + 0.5) * self.resolution

    def occupied_centres(self) -> FloatArray:
        """(M, 3) centres of the voxels that are not free for fingers [m], but for the
        supports (boxes of their own in the planning world)."""
        return self.centres(SURFACE, EDGE, HIDDEN, FACE)

    def counts(self) -> dict[str, int]:
        """Voxels per state."""
        values, n = np.unique(self.state, return_counts=True)
        return {STATE_NAMES[int(v)]: int(k) for v, k in zip(values, n, strict=True)}


def region_of(workspace: ArrayLike, params: OccupancyParams) -> FloatArray:
    """(2, 3) the mapped region: the workspace grown by ``params.margin`` (x, y, and up)."""
    box = np.asarray(workspace, dtype=float).reshape(2, 3).copy()
    box[0, :2] -= params.margin
    box[1] += params.margin
    return box


def build_occupancy(surface: SeenSurface | None, region: ArrayLike,
                    edges: ArrayLike | None = None, supports: Sequence[Support] = (),
                    params: OccupancyParams | None = None,
                    faces: ArrayLike | None = None) -> OccupancyMap:
    """The occupancy of ``region`` [[min], [max]] [m] from ``surface`` (None: edges only), the
    edge primitive positions ``edges`` (N, 3) [m] and the points ``faces`` (M, 3) [m] on
    inferred faces (marked where nothing was seen through them), without the known
    ``supports``."""
    p = params or OccupancyParams()
    region = np.asarray(region, dtype=float).reshape(2, 3)
    r = p.resolution
    shape = np.maximum(1, np.ceil((region[1] - region[0]) / r - 1e-9)).astype(np.int64)
    if int(np.prod(shape)) > p.max_voxels:
        raise ValueError(f"the occupancy region {region.tolist()} at {r} m has "
                         f"{int(np.prod(shape))} voxels, more than max_voxels={p.max_voxels}")
    grid = OccupancyMap(region[0], r, np.full(tuple(shape), UNKNOWN, dtype=np.uint8))
    if surface is not None:
        _mark_hidden_and_free(grid, surface, p.hidden_depth)
        pts = _visible_points(surface, region, r)
        pts = pts[~on_supports(pts, supports, p.support_margin)]
        ijk, inside = grid.index(pts)
        grid.surface_points = pts[inside]
        ijk = ijk[inside]
        grid.state[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = SURFACE
    f = np.zeros((0, 3)) if faces is None else np.asarray(faces, dtype=float).reshape(-1, 3)
    if len(f):
        f = f[np.all(np.isfinite(f), axis=1)]
        f = f[~on_supports(f, supports, p.support_margin)]
        ijk, inside = grid.index(f)
        ijk = ijk[inside]
        cell = grid.state[ijk[:, 0], ijk[:, 1], ijk[:, 2]]
        ijk = ijk[(cell == UNKNOWN) | (cell == HIDDEN)]  # not where the camera saw through
        grid.state[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = FACE
    if edges is not None:
        e = np.asarray(edges, dtype=float).reshape(-1, 3)
        e = e[np.all(np.isfinite(e), axis=1)]
        e = e[~on_supports(e, supports, p.support_margin)]
        ijk, inside = grid.index(e)
        ijk = ijk[inside]
        grid.state[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = EDGE
    _clear_supports(grid, supports, p.support_margin)
    return grid


def on_supports(points: FloatArray, supports: Sequence[Support], margin: float
                ) -> NDArray[np.bool_]:
    """(N,) points inside a support box or within ``margin`` [m] above its top."""
    out = np.zeros(len(points), dtype=bool)
    for s in supports:
        lo, hi = np.asarray(s.lower), np.asarray(s.upper) + np.array([0.0, 0.0, margin])
        out |= np.all((points >= lo) & (points <= hi), axis=1)
    return out


def _visible_points(surface: SeenSurface, region: FloatArray, resolution: float) -> FloatArray:
    """The surface's world points inside ``region`` [m], every few pixels: as many as put
    three samples across a voxel at the region's nearest corner."""
    corners = np.array([[x, y, z] for x in region[:, 0] for y in region[:, 1]
                        for z in region[:, 2]])
    depth, _ = surface.depth_at(corners)
    near = float(np.min(depth)) if np.all(depth > 0) else 0.0
    f = float(max(surface.camera.K[0, 0], surface.camera.K[1, 1]))
    stride = max(1, int(resolution * f / (3.0 * near))) if near > 0 else 1
    pts = surface.points(surface.window_of(region[0], region[1]), stride)
    keep = np.all((pts >= region[0]) & (pts <= region[1]), axis=1)
    return pts[keep]


def _mark_hidden_and_free(grid: OccupancyMap, surface: SeenSurface, hidden_depth: float) -> None:
    """Voxel centres in front of the measured depth by more than half a voxel diagonal are
    FREE, behind it by at most ``hidden_depth`` HIDDEN (the rest stays UNKNOWN; the SURFACE
    voxels are marked after this). The camera coordinates are affine in the
    voxel indices, so they are summed per axis (float32) rather than stacked."""
    nx, ny, nz = grid.shape
    r = grid.resolution
    cam = surface.camera
    T_cw = np.linalg.inv(cam.T_world_camera)
    R, t = T_cw[:3, :3], T_cw[:3, 3] + T_cw[:3, :3] @ (grid.lower + 0.5 * r)
    axes = [np.arange(n, dtype=np.float32) * np.float32(r) for n in (nx, ny, nz)]

    def coordinate(row: int) -> NDArray[np.float32]:
        return (axes[0][:, None, None] * np.float32(R[row, 0])
                + axes[1][None, :, None] * np.float32(R[row, 1])
                + axes[2][None, None, :] * np.float32(R[row, 2]) + np.float32(t[row]))

    x, y, z = coordinate(0), coordinate(1), coordinate(2)
    K = cam.K
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.floor(np.float32(K[0, 0]) * x / z + np.float32(K[0, 2] + 0.5))
        v = np.floor(np.float32(K[1, 1]) * y / z + np.float32(K[1, 2] + 0.5))
    inside = (z > 0) & (u >= 0) & (v >= 0) & (u < cam.width) & (v < cam.height)
    seen = np.full(z.shape, np.nan, dtype=np.float32)
    seen[inside] = surface.depth[v[inside].astype(np.int64), u[inside].astype(np.int64)]
    # a voxel is a cube: its centre within half a diagonal of the surface may hold it
    tol = np.float32(0.5 * r * np.sqrt(3.0))
    band = np.float32(max(hidden_depth, float(tol)))
    with np.errstate(invalid="ignore"):
        grid.state[z < seen - tol] = FREE
        grid.state[(z > seen) & (z <= seen + band)] = HIDDEN


def _clear_supports(grid: OccupancyMap, supports: Sequence[Support], margin: float) -> None:
    """Voxels whose centre lies in a support (or within ``margin`` above it) hold nothing the
    support box does not already stand for."""
    if not supports:
        return
    nx, ny, nz = grid.shape
    r = grid.resolution
    for s in supports:
        lo = np.floor((np.asarray(s.lower) - grid.lower) / r).astype(int)
        hi = np.floor((np.asarray(s.upper) + [0.0, 0.0, margin] - grid.lower) / r).astype(int)
        lo = np.clip(lo, 0, [nx, ny, nz])
        hi = np.clip(hi, 0, [nx, ny, nz])
        if np.all(hi > lo):
            # the cells wholly below the support's top (+ margin) are the support
            grid.state[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = SUPPORT
