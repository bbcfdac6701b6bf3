"""The ``oracle`` vision backend: 3D edge primitives straight from the simulator's geometry, as
the left camera sees them (DESIGN §9; what it sees and its limits: docs/oracle.md).

Stages (each timed): ``edges`` (sharp edges and silhouettes of every visible geom, sampled),
``visibility`` (facing, seams between pieces of one body, projection, ray or depth test),
``contours`` (visible runs, linking, splitting), ``colours`` (image patches either side),
``noise`` (optional).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from ega.api import Capture, EgaError, PrimitiveSet, SeenSurface, StageTimer
from ega.vision_backends.oracle.chains import Chain, link_chains, split_by_turn, visible_runs
from ega.vision_backends.oracle.colours import geom_rgba, model_colour_image, side_colours
from ega.vision_backends.oracle.curves import CurveCollector, EdgeSamples
from ega.vision_backends.oracle.meshes import MeshTopology, mesh_edges, mesh_topology
from ega.vision_backends.oracle.noise import apply_noise
from ega.vision_backends.oracle.occupancy import Seams, find_seams, mesh_hull
from ega.vision_backends.oracle.options import parse_options
from ega.vision_backends.oracle.params import OracleParams
from ega.vision_backends.oracle.shapes import (
    box_edges,
    capsule_edges,
    cylinder_edges,
    ellipsoid_edges,
)
from ega.vision_backends.oracle.visibility import (
    image_directions,
    in_image,
    project,
    ray_visible,
    window_visible,
)

GT = mujoco.mjtGeom


@dataclass
class _MeshCache:
    model: Any = None
    topology: dict[int, MeshTopology] = field(default_factory=dict)
    hulls: dict[int, NDArray[np.float64]] = field(default_factory=dict)

    def for_model(self, model: mujoco.MjModel) -> _MeshCache:
        if model is not self.model:
            self.model, self.topology, self.hulls = model, {}, {}
        return self

    def mesh(self, model: mujoco.MjModel, mesh_id: int) -> MeshTopology:
        if mesh_id not in self.topology:
            va, vn = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
            fa, fn = model.mesh_faceadr[mesh_id], model.mesh_facenum[mesh_id]
            self.topology[mesh_id] = mesh_topology(model.mesh_vert[va:va + vn],
                                                   model.mesh_face[fa:fa + fn])
        return self.topology[mesh_id]

    def hull(self, model: mujoco.MjModel, mesh_id: int) -> NDArray[np.float64]:
        if mesh_id not in self.hulls:
            self.hulls[mesh_id] = mesh_hull(self.mesh(model, mesh_id).vertices)
        return self.hulls[mesh_id]


def seen_geoms(model: mujoco.MjModel, params: OracleParams) -> NDArray[np.int64]:
    """Geoms the camera can see: in ``params.geom_groups``, not fully transparent, and of a
    type with edges (planes and height fields have none the oracle models)."""
    alpha = geom_rgba(model)[:, 3]  # the texture leaves alpha alone
    groups = np.isin(model.geom_group, np.asarray(params.geom_groups))
    types = np.isin(model.geom_type, [GT.mjGEOM_BOX, GT.mjGEOM_CYLINDER, GT.mjGEOM_SPHERE,
                                      GT.mjGEOM_ELLIPSOID, GT.mjGEOM_CAPSULE, GT.mjGEOM_MESH])
    return np.flatnonzero(groups & types & (alpha > 0))


def geometry_edges(model: mujoco.MjModel, data: mujoco.MjData, geoms: NDArray[np.int64],
                   C: NDArray[np.float64], params: OracleParams, cache: _MeshCache | None = None
                   ) -> EdgeSamples:
    """Sampled sharp edges and silhouettes (seen from camera centre C [m]) of ``geoms``."""
    cache = (cache or _MeshCache()).for_model(model)
    out = CurveCollector()
    for g in geoms.tolist():
        gtype = int(model.geom_type[g])
        p, R, size = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        args = (g, p, R, size, C, params.spacing, out)
        if gtype == GT.mjGEOM_BOX:
            box_edges(*args)
        elif gtype == GT.mjGEOM_CYLINDER:
            cylinder_edges(*args)
        elif gtype == GT.mjGEOM_CAPSULE:
            capsule_edges(*args)
        elif gtype == GT.mjGEOM_SPHERE:
            ellipsoid_edges(g, p, R, np.full(3, size[0]), C, params.spacing, out)
        elif gtype == GT.mjGEOM_ELLIPSOID:
            ellipsoid_edges(g, p, R, size[:3], C, params.spacing, out)
        elif gtype == GT.mjGEOM_MESH:
            topo = cache.mesh(model, int(model.geom_dataid[g]))
            mesh_edges(g, topo, p, R, C, params.sharp_angle, params.link_max_angle,
                       params.mesh_silhouette_max_turn, params.spacing, out)
    return out.build()


def surface_edge_mask(samples: EdgeSamples, seams: Seams, C: NDArray[np.float64],
                      sharp_angle: float) -> NDArray[np.bool_]:
    """(N,) samples that are edges of the bodies' surfaces seen from C [m].

    Silhouette samples pass unless they lie inside another piece of their body. A sharp-edge
    sample needs a front-facing face; where one of its faces is covered by another piece, the
    covering surface's normal replaces that face's, and the sample stays only if the surface
    still creases by more than ``sharp_angle`` [rad] there or turns away from the camera (a
    silhouette of the body). Samples with both faces covered are inside seams.
    """
    view = C - samples.position
    fa = np.einsum("ij,ij->i", np.nan_to_num(seams.normal_a), view) > 0
    fb = np.einsum("ij,ij->i", np.nan_to_num(seams.normal_b), view) > 0
    silhouette = np.isnan(samples.normal_a[:, 0])
    covered = seams.covered_a | seams.covered_b
    cos = np.einsum("ij,ij->i", np.nan_to_num(seams.normal_a), np.nan_to_num(seams.normal_b))
    crease = cos < np.cos(sharp_angle)
    sharp = (fa | fb) & (~covered | crease | (fa != fb))
    return ~seams.inside & ~(seams.covered_a & seams.covered_b) & (silhouette | sharp)


@dataclass
class OracleBackend:
    """The ``oracle`` backend (parameters: :class:`OracleParams`).

    ``perceive`` needs a simulator capture: ``capture.world`` with MuJoCo ``model`` and ``data``
    (poses as in ``data.geom_xpos/geom_xmat``) and ``capture.left`` (RGB, for the colours; else
    ``capture.segmentation`` and the model's colours); ``visibility='depth'`` also needs
    ``capture.depth`` (the left view's z-depth [m]) and uses ``capture.segmentation``.
    ``last_timing`` holds the stage times [s] of the last call.
    """

    params: OracleParams = field(default_factory=OracleParams)
    name: str = "oracle"
    last_timing: StageTimer | None = field(default=None, compare=False)
    _cache: _MeshCache = field(default_factory=_MeshCache, repr=False, compare=False)

    def with_seed(self, seed: int) -> OracleBackend:
        """The same backend with the noise seed set (no effect while noise is off)."""
        if self.params.noise is None:
            return self
        return OracleBackend(replace(self.params, noise=replace(self.params.noise, seed=seed)))

    def with_options(self, options: Mapping[str, str]) -> OracleBackend:
        """The same backend with parameters overridden from strings, as the CLI gives them:
        ``spacing=0.004``, ``noise=on``, ``noise.depth_sigma=0.003`` (a ``noise.*`` key turns
        noise on). Unknown keys raise :class:`InputError` listing the valid ones."""
        return OracleBackend(parse_options(self.params, options))

    def perceive(self, capture: Capture, timer: StageTimer | None = None) -> PrimitiveSet:
        """3D primitives and contours of the capture's simulated scene, world frame."""
        timer = timer if timer is not None else StageTimer()
        self.last_timing = timer
        p = self.params
        model, data = _world(capture)
        camera = capture.calibration.left
        C = camera.position
        seg = capture.segmentation if p.use_segmentation else None
        if seg is not None:
            seg = _image(seg, "segmentation", camera)
        cache = self._cache.for_model(model)
        with timer.stage("edges"):
            geoms = seen_geoms(model, p)
            samples = geometry_edges(model, data, geoms, C, p, cache)
        with timer.stage("visibility"):
            mesh_geoms = [g for g in geoms.tolist() if model.geom_type[g] == GT.mjGEOM_MESH]
            hulls = {g: cache.hull(model, int(model.geom_dataid[g])) for g in mesh_geoms}
            seams = find_seams(samples, model, data, geoms, p.probe_distance, p.inside_margin,
                               hulls)
            keep = surface_edge_mask(samples, seams, C, p.sharp_angle)
            uv, z = project(camera, samples.position)
            border = p.border_px + p.color_offset_px + p.color_patch_radius_px
            keep &= in_image(uv, camera.width, camera.height, border)
            where = np.flatnonzero(keep)
            if p.visibility == "ray":
                keep[where] = ray_visible(model, data, C, samples.position[where],
                                          p.geom_groups, p.depth_tolerance,
                                          p.depth_tolerance_relative)
            else:
                keep[where] = window_visible(uv[where], z[where], samples.geom[where],
                                             _image(capture.depth, "depth", camera), seg,
                                             p.visibility_window_px, p.depth_tolerance,
                                             p.depth_tolerance_relative)
        with timer.stage("contours"):
            chains = self._contours(samples, keep, model)
            order = np.concatenate([c.index for c in chains]) if chains else np.zeros(0, int)
            sign = np.concatenate([c.sign for c in chains]) if chains else np.zeros(0)
            position = samples.position[order]
            direction = samples.tangent[order] * sign[:, None]
            pixel = uv[order]
            lengths = [len(c) for c in chains]
            contours = tuple(np.split(np.arange(len(order)), np.cumsum(lengths)[:-1])) \
                if chains else ()
        with timer.stage("colours"):
            image = self._colour_image(capture, model, seg)
            s = np.cross(C - position, direction)
            s2d = image_directions(camera, position, s)
            left, middle, right = side_colours(image, pixel, s2d, p.color_offset_px,
                                               p.color_patch_radius_px)
        if p.noise is not None and len(position):
            with timer.stage("noise"):
                noisy = apply_noise(position, direction, (left, middle, right), C,
                                    camera.optical_axis, p.noise)
                position, direction = noisy.position, noisy.direction
                left, middle, right = noisy.color_left, noisy.color_middle, noisy.color_right
                pixel = project(camera, position)[0]
        surface = None
        if capture.depth is not None:
            surface = SeenSurface(_image(capture.depth, "depth", camera), camera, "rendered")
        return PrimitiveSet(position=position, direction=direction, phase=np.zeros(len(order)),
                            color_left=left, color_middle=middle, color_right=right,
                            contours=contours, camera_position=C, pixel=pixel,
                            surface=surface)

    def _contours(self, samples: EdgeSamples, keep: NDArray[np.bool_], model: mujoco.MjModel
                  ) -> list[Chain]:
        p = self.params
        chains = visible_runs(samples.curve, samples.closed, keep)
        body = np.asarray(model.geom_bodyid)[samples.geom]
        chains = link_chains(chains, samples.position, samples.tangent, body, samples.curve,
                             p.link_max_gap, p.link_max_angle, p.spacing)
        if p.max_contour_turn_deg is not None:
            limit = math.radians(p.max_contour_turn_deg)
            chains = [piece for c in chains for piece in split_by_turn(c, samples.tangent, limit)]
        return [c for c in chains if len(c) >= max(1, p.min_contour_samples)]

    def _colour_image(self, capture: Capture, model: mujoco.MjModel,
                      seg: NDArray | None) -> NDArray[np.float64]:
        p = self.params
        if p.color_source == "image" and capture.left is not None:
            left = _image(capture.left, "left", capture.calibration.left)
            return np.asarray(left, dtype=float)[..., :3] / 255.0
        segmentation = seg if seg is not None else capture.segmentation
        if segmentation is None:
            raise EgaError("oracle backend: colours need capture.left (RGB) or "
                           "capture.segmentation; the capture has neither")
        return model_colour_image(model, segmentation, p.background_color)


def _world(capture: Capture) -> tuple[mujoco.MjModel, mujoco.MjData]:
    world = capture.world
    model, data = getattr(world, "model", None), getattr(world, "data", None)
    if not isinstance(model, mujoco.MjModel) or not isinstance(data, mujoco.MjData):
        raise EgaError("oracle backend needs a simulator capture: capture.world with MuJoCo "
                       f"'model' and 'data' (got {type(world).__name__}); use the stereo "
                       "backend for real images")
    return model, data


def _image(image: NDArray | None, name: str, camera: Any) -> NDArray:
    if image is None:
        raise EgaError(f"oracle backend needs capture.{name} of the left view; the capture has "
                       "none")
    image = np.asarray(image)
    if image.shape[:2] != (camera.height, camera.width):
        raise EgaError(f"oracle backend: capture.{name} is {image.shape[1]}x{image.shape[0]} "
                       f"but the left camera is {camera.width}x{camera.height}")
    return image
