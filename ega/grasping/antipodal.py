"""A non-EGA baseline: antipodal point-pair grasps on a point cloud, in the spirit of GPD's
candidate generator (ten Pas et al. 2017) — but scored by antipodality, not by a classifier.

1. A point cloud with outward normals: rays cast from several virtual viewpoints around the
   workspace (``views="multi"``, like the multi-view clouds VGN and GPD fuse in simulation; needs
   the simulator handle of the capture), or the left camera's depth image back-projected
   (``views="left"``: one view rarely shows two opposite faces of an object).
2. Keep the points in the region of interest that lie above the support (the floor and other
   static geometry is not hit by the rays; for ``left``, the lowest 1 % of the cloud is the
   support).
3. Sample point pairs (p1, p2) with distance in [min_width, max_width] whose connecting line lies
   inside both friction cones: (−n1)·v ≥ cos μ and n2·v ≥ cos μ, v = (p2 − p1)/|p2 − p1|.
   Score = min of the two cosines (1 = perfectly antipodal).
4. TCP frames: X_TCP = v, origin the midpoint, Z_TCP the direction ⟂ X closest to straight down
   (and ``tilts`` rotated about X from there), Y_TCP = Z × X — right-handed, as DESIGN §4.
5. Non-maximum suppression, best first.

The grasps are returned in the core's form as closing EGA-1-like oppositions (so an embodiment's
``realise`` maps them onto its hand); :class:`ega.grasping.grasp_sources.AntipodalSource` relabels
them ``ega = 0`` (not an EGA).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from ega.geometry.oppositions import CLOSE, Oppositions
from ega.geometry.vectors import frames
from ega.specs import Capture

NOT_EGA = 0
"""``Oppositions.ega`` of a grasp that is not an elementary grasping action."""


@dataclass(frozen=True)
class AntipodalParams:
    """Settings of the antipodal sampler."""

    views: str = "multi"
    """``multi`` (ray-cast views around the workspace) or ``left`` (the depth image)."""
    n_views: int = 6
    """Viewpoints for ``multi``, evenly spaced in azimuth."""
    view_elevation: float = math.radians(55.0)
    """Elevation of the viewpoints above the work surface [rad]."""
    view_distance: float = 0.7
    """Distance of the viewpoints from the workspace centre [m]."""
    rays: tuple[int, int] = (120, 90)
    """Rays per view (columns, rows) over a 50° × 40° field of view."""
    voxel: float = 0.004
    """The cloud is thinned to one point per voxel of this edge [m]."""
    min_height: float = 0.005
    """Points less than this above the support are the support [m]."""
    seeds: int = 600
    """First contacts sampled per capture."""
    min_width: float = 0.008
    """Smallest contact distance [m]."""
    clearance: float = 0.01
    """Each finger opens up to this far outside its contact (within d_max) [m]."""
    min_clearance: float = 0.002
    """... and at least this far: contacts wider than d_max − 2·this are not sampled [m]."""
    friction_angle: float = math.radians(20.0)
    """μ: half-angle of the friction cones [rad]."""
    tilts: tuple[float, ...] = (0.0, math.radians(30.0), math.radians(-30.0))
    """Approach directions tried per pair: rotations about X_TCP from the most downward [rad]."""
    nms_distance: float = 0.01
    """Two grasps with centres this close and axes within 15° are one [m]."""
    max_grasps: int = 300
    """Keep at most this many grasps per capture."""


@dataclass(frozen=True, eq=False)
class PointCloud:
    """Points [m] with unit outward normals, world frame."""

    points: NDArray[np.float64]
    normals: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.points)


def point_cloud(capture: Capture, roi: ArrayLike, params: AntipodalParams) -> PointCloud:
    """The capture's point cloud inside ``roi`` ([[min], [max]] [m]), above the support."""
    roi = np.asarray(roi, float)
    if params.views == "multi":
        if capture.world is None:
            from ega.errors import EgaError

            raise EgaError("antipodal grasps with views=multi need a simulated capture; use "
                           "views=left for a depth image")
        P, N = _ray_cloud(capture.world, roi, params)
        support = roi[0, 2]
    elif params.views == "left":
        P, N = _depth_cloud(capture)
        support = float(np.percentile(P[:, 2], 1.0)) if len(P) else 0.0
    else:
        from ega.errors import UnknownNameError

        raise UnknownNameError("point-cloud views", params.views, ["left", "multi"])
    keep = np.all((P >= roi[0]) & (P <= roi[1]), axis=1) & (P[:, 2] > support + params.min_height)
    P, N = P[keep], N[keep]
    if len(P):
        _, first = np.unique(np.floor(P / params.voxel).astype(np.int64), axis=0,
                             return_index=True)
        first.sort()
        P, N = P[first], N[first]
    return PointCloud(P, N)


def _ray_cloud(world: object, roi: NDArray, params: AntipodalParams
               ) -> tuple[NDArray, NDArray]:
    """The multi-view cloud of a simulated world: ``world.cast_rays(origin, directions)``
    (:meth:`ega.sim.world.World.cast_rays`) from ``params.n_views`` viewpoints around the
    region."""
    centre = np.array([(roi[0, 0] + roi[1, 0]) / 2, (roi[0, 1] + roi[1, 1]) / 2, roi[0, 2]])
    nu, nv = params.rays
    u = np.tan(np.linspace(-1, 1, nu) * math.radians(25.0))
    v = np.tan(np.linspace(-1, 1, nv) * math.radians(20.0))
    uu, vv = np.meshgrid(u, v)
    pts, nrm = [], []
    for k in range(params.n_views):
        az = 2 * math.pi * k / params.n_views
        e = params.view_elevation
        eye = centre + params.view_distance * np.array([math.cos(e) * math.cos(az),
                                                        math.cos(e) * math.sin(az), math.sin(e)])
        z = (centre - eye) / np.linalg.norm(centre - eye)
        x = np.cross(z, [0.0, 0.0, 1.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        dirs = z + uu.reshape(-1, 1) * x + vv.reshape(-1, 1) * y
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        dist, normal = world.cast_rays(eye, dirs)  # type: ignore[attr-defined]
        hit = dist >= 0
        pts.append(eye + dirs[hit] * dist[hit, None])
        nr = normal[hit]
        flip = np.sum(nr * dirs[hit], axis=1) > 0  # face the viewpoint
        nr[flip] *= -1
        nrm.append(nr)
    return np.concatenate(pts), _unit(np.concatenate(nrm))


def _depth_cloud(capture: Capture) -> tuple[NDArray, NDArray]:
    cam = capture.calibration.left
    depth = np.asarray(capture.depth, float)
    h, w = depth.shape
    vv, uu = np.mgrid[0:h, 0:w]
    rays = np.stack([uu, vv, np.ones_like(uu)], axis=-1) @ np.linalg.inv(cam.K).T
    Pc = rays * depth[..., None]
    P = Pc @ cam.T_world_camera[:3, :3].T + cam.T_world_camera[:3, 3]
    du = P[1:-1, 2:] - P[1:-1, :-2]
    dv = P[2:, 1:-1] - P[:-2, 1:-1]
    N = np.cross(dv, du)
    P = P[1:-1, 1:-1]
    z = depth[1:-1, 1:-1]
    ok = (z > 0) & np.isfinite(z) & (np.linalg.norm(du, axis=-1) < 0.02 * z) & \
        (np.linalg.norm(dv, axis=-1) < 0.02 * z)
    P, N = P[ok], _unit(N[ok])
    flip = np.sum(N * (cam.position - P), axis=1) < 0
    N[flip] *= -1
    return P, N


def _unit(a: NDArray) -> NDArray[np.float64]:
    n = np.linalg.norm(a, axis=1, keepdims=True)
    return a / np.where(n > 0, n, 1.0)


def antipodal_grasps(cloud: PointCloud, max_aperture: float, params: AntipodalParams,
                     rng: np.random.Generator) -> tuple[Oppositions, int]:
    """Grasps on ``cloud`` for virtual fingers opening up to ``max_aperture`` [m], best first,
    and the number of antipodal pairs found before the frames were made."""
    max_width = max_aperture - 2 * params.min_clearance
    if len(cloud) < 2 or max_width <= params.min_width:
        return Oppositions.empty(), 0
    P, N = cloud.points, cloud.normals
    tree = cKDTree(P)
    first = rng.choice(len(P), size=min(params.seeds, len(P)), replace=False)
    cos_mu = math.cos(params.friction_angle)
    i_list, j_list = [], []
    for i, nbrs in zip(first, tree.query_ball_point(P[first], max_width), strict=True):
        j = np.asarray(nbrs, dtype=np.int64)
        if len(j) == 0:
            continue
        i_list.append(np.full(len(j), i))
        j_list.append(j)
    if not i_list:
        return Oppositions.empty(), 0
    i, j = np.concatenate(i_list), np.concatenate(j_list)
    d = np.linalg.norm(P[j] - P[i], axis=1)
    ok = d >= params.min_width
    i, j, d = i[ok], j[ok], d[ok]
    v = (P[j] - P[i]) / d[:, None]
    c1, c2 = -np.sum(N[i] * v, axis=1), np.sum(N[j] * v, axis=1)
    ok = (c1 >= cos_mu) & (c2 >= cos_mu)
    i, j, d, v = i[ok], j[ok], d[ok], v[ok]
    score = np.minimum(c1[ok], c2[ok])
    pairs = len(i)
    down = np.array([0.0, 0.0, -1.0])
    z0 = down - (v @ down)[:, None] * v
    steep = np.linalg.norm(z0, axis=1) > 0.3  # the pair is not (nearly) vertical
    i, j, d, v, z0, score = i[steep], j[steep], d[steep], v[steep], z0[steep], score[steep]
    z0 = _unit(z0)
    y0 = np.cross(z0, v)
    tcps, widths, scores = [], [], []
    for tilt in params.tilts:
        z = math.cos(tilt) * z0 + math.sin(tilt) * y0
        tcps.append(frames((P[i] + P[j]) / 2, v, np.cross(z, v), z))
        widths.append(d)
        scores.append(score - 0.01 * abs(tilt))  # the most downward approach first on a tie
    tcp, width, s = np.concatenate(tcps), np.concatenate(widths), np.concatenate(scores)
    keep = _nms(tcp, s, params.nms_distance, params.max_grasps)
    tcp, width = tcp[keep], width[keep]
    n = len(keep)
    grasps = Oppositions(
        tcp=tcp, aperture=np.minimum(width + 2 * params.clearance, max_aperture),
        sense=np.full(n, CLOSE, np.int8), ega=np.full(n, 1, np.int8),
        parents=np.full((n, 2), -1, np.int64), contours=np.full((n, 2), -1, np.int64),
        normal=-tcp[:, :3, 2], parent_distance=width, source=np.arange(n, dtype=np.int64))
    return grasps, pairs


def _nms(tcp: NDArray, score: NDArray, distance: float, limit: int) -> NDArray[np.int64]:
    """At most ``limit`` indices, best first, dropping grasps near a better one (centre within
    ``distance`` [m], closing axis and approach each within 15°)."""
    order = np.argsort(-score, kind="stable")
    cos_max = math.cos(math.radians(15.0))
    kept = np.zeros((limit, 9))  # centre, X, Z of each kept grasp
    keep: list[int] = []
    for k in order:
        if len(keep) >= limit:
            break
        c, x, z = tcp[k, :3, 3], tcp[k, :3, 0], tcp[k, :3, 2]
        if keep:
            K = kept[: len(keep)]
            near = np.linalg.norm(K[:, :3] - c, axis=1) < distance
            same = (np.abs(K[:, 3:6] @ x) >= cos_max) & (K[:, 6:] @ z >= cos_max)
            if np.any(near & same):
                continue
        kept[len(keep)] = np.concatenate([c, x, z])
        keep.append(int(k))
    return np.asarray(keep, dtype=np.int64)
