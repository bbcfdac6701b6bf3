"""Every parameter of the ``oracle`` vision backend, named, documented and defaulted."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

ColorSource = Literal["image", "model"]
Visibility = Literal["ray", "depth"]


@dataclass(frozen=True)
class NoiseParams:
    """The oracle's optional noise model (off unless ``OracleParams.noise`` is set).

    Position noise imitates stereo triangulation: along the viewing ray it grows with the square
    of the depth z (σ_ray = ``depth_sigma`` · (z / ``reference_distance``)²), across the ray
    linearly (σ_lat = ``lateral_sigma`` · z / ``reference_distance``: a fixed pixel error), and
    both are multiplied by (1 + ``eccentricity_gain`` · θ), θ the angle between the ray and the
    optical axis [rad]. Directions are tilted by an angle α ~ N(0, ``direction_sigma``) about a
    random axis perpendicular to them; colours get N(0, ``color_sigma``) per channel. Every
    Gaussian draw is truncated at ``truncation`` σ, so the noise is bounded. Draws come from
    ``numpy.random.default_rng(seed)`` created afresh for each ``perceive`` call: the same capture
    and seed give the same primitives.
    """

    seed: int = 0
    """Seed of the generator."""
    depth_sigma: float = 0.002
    """σ along the viewing ray at ``reference_distance`` [m]."""
    lateral_sigma: float = 0.0005
    """σ of each of the two components across the viewing ray at ``reference_distance`` [m]."""
    reference_distance: float = 1.0
    """Camera depth z at which the sigmas above hold [m]."""
    eccentricity_gain: float = 1.0
    """Relative growth of the position sigmas per radian away from the optical axis [1/rad]."""
    direction_sigma_deg: float = 2.0
    """σ of the tilt of each direction [deg]."""
    color_sigma: float = 0.0
    """σ of the colour noise per channel [RGB units, 0..1]; colours are clipped to [0, 1]."""
    truncation: float = 3.0
    """Every draw is clipped to ±``truncation`` σ [σ]."""

    @property
    def direction_sigma(self) -> float:
        """σ of the direction tilt [rad]."""
        return math.radians(self.direction_sigma_deg)


@dataclass(frozen=True)
class OracleParams:
    """Parameters of the ``oracle`` backend (DESIGN §9).

    Edges: sharp edges of every visible geom (boxes: 12 edges; cylinders: both rims; meshes:
    edges whose faces meet at more than ``sharp_angle_deg``, so coplanar triangles merge) and
    silhouettes of curved surfaces (cylinder and capsule sides, spheres, ellipsoids, and mesh
    edges between a front- and a back-facing face), sampled every ``spacing``.
    """

    spacing: float = 0.005
    """Distance between consecutive samples along an edge [m]."""
    sharp_angle_deg: float = 30.0
    """A mesh edge is sharp when the normals of its two faces differ by more than this [deg]."""
    geom_groups: tuple[int, ...] = (0, 1, 2)
    """Only geoms in these MuJoCo groups are seen (the renderer's default visible groups)."""
    visibility: Visibility = "ray"
    """``ray``: a sample is visible when the ray from the camera centre reaches it (MuJoCo ray
    casting); ``depth``: when a pixel near its projection shows it in the rendered depth (and
    segmentation). See :mod:`~ega.vision_backends.oracle.visibility`."""
    depth_tolerance: float = 0.004
    """Visible when nothing is nearer than the sample by more than this [m] ..."""
    depth_tolerance_relative: float = 0.01
    """... plus this fraction of its distance (``depth``: of its depth z) [1]."""
    visibility_window_px: int = 1
    """``depth``: half-size of the pixel window searched for the sample's surface [px] (1 → 3×3)."""
    use_segmentation: bool = True
    """``depth``: also require the window pixel to belong to the sample's own geom (when the
    capture has a segmentation image)."""
    border_px: int = 2
    """Samples closer than this to the image border, beyond the colour patches, are dropped [px]."""
    color_source: ColorSource = "image"
    """``image``: mean RGB of the rendered left image (shading included, as a camera measures);
    ``model``: mean geom rgba of the segmented pixels (no shading). Without a left image the
    backend uses ``model``."""
    color_offset_px: float = 4.0
    """Distance from the projected edge to the centre of each side patch [px]."""
    color_patch_radius_px: int = 1
    """Half-size of the square colour patches [px] (1 → 3×3 pixels averaged)."""
    background_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Colour of pixels showing no geom, for ``color_source='model'`` [RGB]."""
    min_contour_samples: int = 3
    """Contours (continuous visible runs of an edge) with fewer samples are dropped, with their
    samples."""
    link_max_gap: float = 0.0075
    """Contours of one body whose ends are closer than this are linked into one ... [m]"""
    link_max_angle_deg: float = 30.0
    """... when their end directions differ by less than this [deg] (cup rims made of several
    pieces become one contour; box corners stay apart)."""
    mesh_silhouette_max_turn_deg: float = 75.0
    """Mesh silhouette chains (zig-zags across the triangles of a curved surface) continue
    through vertices where they turn by up to this [deg]; their tangents are smoothed."""
    max_contour_turn_deg: float | None = 90.0
    """A contour whose direction turns by more than this in total is cut into equal-turn pieces
    (a rim circle → 4 arcs, so that opposite arcs can pair); None keeps it whole [deg]."""
    probe_distance: float = 0.001
    """How far into each face of a sharp edge the covered-face probe looks [m] (see
    ``occupancy``)."""
    inside_margin: float = 0.0002
    """A probe is inside another geom of the same body when deeper than this [m]."""
    noise: NoiseParams | None = None
    """The noise model; None (default) for exact primitives."""

    def __post_init__(self) -> None:
        checks = [
            (self.spacing > 0, "spacing", "a positive length [m]"),
            (0 < self.sharp_angle_deg < 180, "sharp_angle_deg", "an angle in (0, 180) [deg]"),
            (self.visibility in ("ray", "depth"), "visibility", "'ray' or 'depth'"),
            (self.color_source in ("image", "model"), "color_source", "'image' or 'model'"),
            (self.depth_tolerance >= 0 and self.depth_tolerance_relative >= 0,
             "depth_tolerance", "non-negative tolerances"),
            (self.visibility_window_px >= 0 and self.color_patch_radius_px >= 0,
             "visibility_window_px", "non-negative pixel counts"),
            (self.min_contour_samples >= 1, "min_contour_samples", "at least 1"),
            (self.max_contour_turn_deg is None or self.max_contour_turn_deg > 0,
             "max_contour_turn_deg", "a positive angle [deg] or None"),
        ]
        for ok, name, expected in checks:
            if not ok:
                raise ValueError(f"OracleParams.{name}: expected {expected}, got "
                                 f"{getattr(self, name)!r}")

    @property
    def sharp_angle(self) -> float:
        """``sharp_angle_deg`` [rad]."""
        return math.radians(self.sharp_angle_deg)

    @property
    def mesh_silhouette_max_turn(self) -> float:
        """``mesh_silhouette_max_turn_deg`` [rad]."""
        return math.radians(self.mesh_silhouette_max_turn_deg)

    @property
    def link_max_angle(self) -> float:
        """``link_max_angle_deg`` [rad]."""
        return math.radians(self.link_max_angle_deg)
