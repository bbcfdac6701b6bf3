"""Every parameter of the stereo front end, named and documented, with the notes' defaults.

Defaults follow ``notes/vision-frontend.md`` §13 (marked there [P] unless stated). Lengths in the
image are in pixels, angles in radians, depths in metres. All dataclasses are frozen; derive a
variant with :func:`dataclasses.replace`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from ega.api import InputError


@dataclass(frozen=True)
class FilterParams:
    """The monogenic filter: a log-Gabor radial band-pass and its Riesz transform (notes §2)."""

    wavelength: float = 8.0
    """λ₀, centre wavelength of the log-Gabor band-pass [px] (f₀ = 1/λ₀ cycles/px)."""
    sigma_onf: float = 0.55
    """σ_onf, ratio of the log-Gabor's width to its centre frequency (0.55 ≈ 2 octaves)."""
    n_scales: int = 1
    """Number of scales; with more than one the even and odd responses of scales
    λ₀·mult^k are summed (as Kovesi's ``phasecongmono``)."""
    scale_mult: float = 2.0
    """Wavelength ratio between successive scales."""
    pad: int = 16
    """Mirror padding on each side before the FFT, against wrap-around artefacts [px]."""
    channels: str = "rgb"
    """What is filtered: ``luminance`` (Y = 0.299 R + 0.587 G + 0.114 B, the paper's) or
    ``rgb`` (each colour channel, keeping at every pixel the channel with the largest
    amplitude, so an edge between two colours of equal luminance is an edge too)."""


@dataclass(frozen=True)
class IDimParams:
    """Intrinsic dimensionality and edge candidates (notes §3)."""

    window_sigma: float | None = None
    """σ_w of the Gaussian window of the orientation variance [px]; None → λ₀/2."""
    magnitude_percentile: float = 95.0
    """x = A / (A + A_ref) with A_ref = ``magnitude_scale`` × this percentile of A [%]."""
    magnitude_scale: float = 0.5
    """Multiplier of the percentile in A_ref (the notes give 1.0; 0.5 keeps edges of medium
    contrast in scenes where a few strong edges dominate the statistic)."""
    magnitude_floor: float = 2.0
    """Lower bound of A_ref in grey levels of the 0–255 luminance, so that a nearly empty image
    does not turn its noise into edges."""
    noise: str = "sensor"
    """The noise model behind the threshold T subtracted from A before normalising,
    x = (A − T)⁺ / ((A − T)⁺ + A_ref): ``sensor`` — the image's noise σ (Immerkær's estimate
    away from edges) through the filter's noise gain, T = μ + k·σ_A of the amplitude that noise
    produces (:mod:`~ega.vision_backends.stereo.noise`); ``median`` — a Rayleigh model fitted
    to the median amplitude (Kovesi), which on textured images takes the texture for noise
    (the default scene's textured pair: T = 13.2 instead of 0.47 grey levels, 202 primitives
    instead of 906; on flat colours both give the same)."""
    noise_k: float = 3.0
    """k of the noise threshold T = μ + k·σ_A, in standard deviations of the noise amplitude
    A (of the model ``noise``). 0 disables the threshold."""
    i1d_threshold: float = 0.3
    """τ₁: a candidate needs c_i1D ≥ τ₁ and c_i1D ≥ max(c_i0D, c_i2D)."""


@dataclass(frozen=True)
class ExtractParams:
    """Sparse 2D primitives: winner-take-all, sub-pixel position and colours (notes §4, §5)."""

    spacing: float = 5.0
    """s, the primitive spacing [px]; the WTA accepts no two primitives closer than 0.8 s."""
    wta_radius_factor: float = 0.8
    """r_min = this × s [px]."""
    color_inner: float = 1.5
    """d₀, side colours are sampled from this distance off the edge [px] ..."""
    color_outer: float | None = None
    """d₁, ... to this distance [px]; None → s/2 + 1 (3.5 px for s = 5)."""
    middle_halfwidth: float = 0.75
    """Half width of the middle colour strip [px]."""
    color_samples: int = 3
    """Samples per axis (normal and tangent) in each colour area."""
    border: int = 6
    """Primitives closer than this to the image border are dropped [px]."""
    max_subpixel_shift: float = 0.75
    """Parabolic sub-pixel shifts along the normal are clipped to this [px]."""


@dataclass(frozen=True)
class MatchParams:
    """Stereo correspondence along the (rectified, horizontal) epipolar lines (notes §7)."""

    row_window: float = 5.0
    """|v_R − v_L| ≤ this [px]: the right primitive's line is intersected with row v_L, so a
    match shifted along a slanted edge (aperture problem) is still found."""
    min_epipolar_angle: float = math.radians(12.0)
    """α_epi: left primitives whose tangent is closer than this to the rows are not matched."""
    z_range: tuple[float, float] | None = None
    """Depth range [m] searched, (near, far): disparities f·B/far … f·B/near. None: the depths
    of the capture's workspace (:attr:`~ega.specs.Capture.workspace`: its corners' depths in
    the rectified left camera, ± ``workspace_margin``), or, where the capture does not say, the
    full range (0 … half the image width in disparity)."""
    workspace_margin: float = 0.05
    """Added to both ends of the workspace's depth range [m]."""
    sigma_theta: float = math.radians(15.0)
    """σ_θ of the orientation similarity s_θ = exp(−Δθ²/(2σ_θ²)) [rad]."""
    weights: tuple[float, float, float] = (1 / 3, 1 / 3, 1 / 3)
    """Weights (w_θ, w_ω, w_c) of orientation, phase and colour similarity."""
    min_similarity: float = 0.7
    """τ_S: a match needs S ≥ this."""
    uniqueness_ratio: float = 0.9
    """The best competitor at a different disparity must score S₂ ≤ ratio × S₁."""
    uniqueness_gap: float = 2.0
    """Candidates within this many px of the best disparity are the same edge, not rivals."""
    lr_tolerance: float = 1.5
    """Left–right check: the right primitive's own best left match must lie within this many
    px of the pair's disparity [px]."""
    prior_radius: int = 3
    """The dense match seeds the edge matching: a left primitive's candidates must agree with
    the disparities SGBM found within this many px of it [px, full scale]; 0 turns the
    prior off (the paper's matching alone)."""
    prior_tolerance: float = 1.5
    """... within this many px beyond their range [px]."""


@dataclass(frozen=True)
class ReconParams:
    """3D primitives by plane intersection, with first-order uncertainty (notes §8)."""

    min_plane_angle: float = math.radians(0.5)
    """Reject when the back-projected planes meet at less than this angle [rad]. The notes
    propose 5°, but the planes of an edge at image angle α from the rows meet at only about
    (B/Z)·sin α — under 7° even for a vertical edge at 1 m with B = 0.12 m — so 5° would
    discard most of the scene; ill-conditioned edges are removed by ``min_epipolar_angle``."""
    sigma_perpendicular: float = 0.2
    """σ_x⊥ of a 2D primitive's position across the edge [px] (input of the covariance). The
    notes propose 0.4 px; with 0.2 px the median 3D position error is ≈ 0.4 σ along the worst
    axis on the simulator scenes (default, complex-1, complex-3 from the rx60 rig)."""
    sigma_theta: float = math.radians(1.0)
    """σ_θ of a 2D primitive's orientation [rad] (input of the covariance). The notes propose
    3°, which made the reported σ_Θ about 3× the actual errors; with 1° the median of
    (orientation error / σ_Θ) is 0.6–0.7, that of |N(0, 1)|, on the same scenes (the tail is
    heavier: corners, silhouettes and mismatches). σ_Θ feeds ``direction_sigma`` and hence the
    uncertainty-aware co-planarity rule."""
    from_dense: bool = True
    """Left primitives the edge matcher leaves unmatched (edges near the rows, where it cannot
    work; rivals it could not tell apart) take their depth from the dense match where that is
    unambiguous (:func:`~ega.vision_backends.stereo.reconstruct.from_dense`)."""
    dense_spread: float = 1.0
    """... where SGBM's disparities within ``match.prior_radius`` of the primitive span at most
    this [px] (not across a depth jump)."""
    dense_below_angle: float = math.radians(20.0)
    """Edge matches whose tangent lies closer than this to the rows take the dense depth
    instead where it is unambiguous (as ``from_dense``): an edge's disparity is uncertain by
    σ⊥ / sin α along the rows. Measured with 12°, 16°, 20°, 25°: within 1 px 91.8, 92.8, 93.7,
    93.9 % on the default scene's textured pair (906, 889, 870, 856 primitives with the
    plain cut ``match.min_epipolar_angle``; this keeps those the dense match has no depth
    for), 84.4–85.6 % on the real Motorcycle pair. 0 keeps every edge match (the paper's)."""
    dense_sigma: float = 0.25
    """σ of SGBM's disparity [px] (its median error on the rendered textured scenes is
    0.1–0.3 px), for the covariance of those primitives."""
    dense_direction_sigma: float = math.radians(5.0)
    """σ of their direction (from the depths ±``dense_step`` px along the edge) [rad]."""
    dense_step: float = 4.0
    """The direction of such a primitive: from the dense depths this far along its 2D tangent
    on either side [px]."""
    near_side: bool = True
    """Left primitives still unmatched at a depth jump (where the dense disparities around them
    span more than ``dense_spread``) are matched with a window on their near side only
    (:mod:`~ega.vision_backends.stereo.occluding`); false: they are dropped."""
    near_side_min_score: float = 0.9
    """... and kept when the window's ZNCC reaches this [-]."""
    near_side_length: int = 4
    """Half length of the window along the edge [px]."""
    near_side_depth: int = 6
    """Depth of the window from the edge into the near side [px]."""
    near_side_offset: float = 4.0
    """The near side is the one whose dense disparity this far off the edge is larger [px]."""
    near_side_step: float = 0.25
    """Disparity step of the search [px]."""
    near_side_tolerance: float = 1.5
    """The search spans the dense window's disparities widened by this on both ends [px]."""
    near_side_agreement: float = 1.0
    """Two independent measurements must agree at a depth jump, within this [px]: an edge
    match there is dropped when its near-side window finds a confident disparity (score ≥
    ``near_side_min_score``) that differs from the edge match's by more, and a primitive
    matched by its near side alone is kept only when its disparity lies this close to the
    dense window's nearest (largest) one. On the real Motorcycle pair the edge matches at a
    jump whose near side disagreed were 40 % within 1 px of the truth, those it confirmed
    95 %; the near-side matches within 1 px of the dense near end 87 %, the others 66 %.
    Where the near side has no texture (flat-coloured faces) nothing is dropped. A negative
    value turns both checks off."""


@dataclass(frozen=True)
class GroupParams:
    """Contours by good continuation in 2D, checked in 3D (notes §9)."""

    max_distance_factor: float = 2.5
    """Link candidates lie within this × s in the left image [px / s]."""
    proximity_factor: float = 2.5
    """g_p = exp(−(d/(this × s))²). The notes propose 1.5, but with τ_g = 0.5 that cuts every
    link longer than 1.25 s and breaks contours at the ordinary WTA gaps of 6–8 px; with 2.5 a
    collinear, similar neighbour links up to about 2 s."""
    sigma_alpha: float = math.radians(20.0)
    """σ_α of collinearity and co-circularity [rad]."""
    position_tolerance: float = 1.0
    """Chord angles a_i, a_j are shrunk towards 0 by atan(tol / d), allowing for the sub-pixel
    position noise of each primitive (about ±0.5 px on aliased edges) [px]."""
    min_affinity: float = 0.35
    """τ_g: link when the affinity G·M ≥ τ_g (and the link is the mutual best on each side).
    The notes give 0.5; on textured surfaces the sides' colours vary along an edge, which
    lowers M: with 0.35 the stereo pile (seed 3, 20 rounds) removed 73 % of the objects
    instead of 65 % (docs/stereo.md, "Edges in clutter")."""
    min_length: int = 3
    """Contours shorter than this many primitives are dropped (their primitives are kept)."""
    max_3d_distance_factor: float = 3.0
    """3D check: ‖X_j − X_i‖ ≤ this × d_2D × Z / f."""
    max_3d_angle: float = math.radians(30.0)
    """3D check: angle(Θ_i, Θ_j) ≤ max(this, ``angle_sigmas`` × σ) [rad], σ the combined
    first-order orientation uncertainty of the two primitives."""
    angle_sigmas: float = 3.0
    """See ``max_3d_angle``."""
    max_turn: float = math.radians(45.0)
    """Contours are split where successive 2D tangents turn by more than this [rad]."""
    refine_window: int = 4
    """Θ of a primitive in a contour is re-estimated from its ±this many contour neighbours'
    positions (the plane intersection alone amplifies a 2D orientation error by about
    1 / (angle between the planes), ≈ 10× for this rig at 1 m); 0 keeps the plane
    intersection's Θ."""


@dataclass(frozen=True)
class DenseParams:
    """Dense depth of the surfaces for the planning world (module ``dense``): OpenCV's
    semi-global matcher on the rectified pair, its left–right and uniqueness checks, then a
    texture-support mask.

    The simulator's floor and object faces are flat-coloured. There SGBM's smoothness term
    carries the disparity of the nearest edge far into the textureless area: right inside a
    face bounded by its own edges, wrong on the floor beside an object (a phantom surface at the
    object's depth; unmasked, 43 % of the floor of the default scene got a depth and 78 % of
    the measured pixels were > 2 cm off). So a depth is kept only at textured pixels
    (``min_texture``, ``texture_radius``) and inside row spans between two textured pixels that
    agree in depth (``span_*``), there interpolated linearly as a plane.
    """

    enabled: bool = True
    """Compute the dense depth and attach it as the primitives' ``surface``
    (``source="disparity"``); False skips the stage (``surface`` is None)."""
    z_range: tuple[float, float] | None = None
    """Depth range searched [m]: disparities f·B/z_max … f·B/z_min (the number rounded up to a
    multiple of 16). None: the depths the rig is set up to see (the calibration's
    ``depth_range``: 0.4–2.0 m for the simulated rigs, which see a table 0.5–1.6 m away), else
    the full range (0 … half the image width in disparity; a pair from a file without
    ``depth_range``). Not the workspace's: SGBM must span what lies behind the workspace too,
    or it matches it wrongly inside the range (ended at the workspace, 3.4–6.2 % of the
    measured pixels of three scenes were > 2 cm off instead of 0.6–1.0 %), and every disparity
    more costs a column at the image's left edge (``pad_left``)."""
    max_width: int = 640
    """Matching width [px]: both images are box-averaged by the smallest integer factor that
    makes them at most this wide (1024 × 768 → 2, 640 × 480 → 1) and the depth is repeated
    back onto the full pixel grid. SGBM's cost grows with width³ (pixels × disparities); the
    simulated 1024 × 768 pair took 1.1 s at full scale, 0.1 s halved. 0: always full scale."""
    block_size: int = 5
    """SGBM matching block (odd) [px at the matching scale]."""
    p1: float = 8.0
    """P1 = this × channels × block² : SGBM's penalty for a disparity change of ±1 between
    neighbours (OpenCV's recommended 8)."""
    p2: float = 32.0
    """P2 = this × channels × block² : SGBM's penalty for larger disparity jumps (32)."""
    uniqueness_ratio: int = 10
    """The best cost must beat the second best (more than one disparity away) by this [%]."""
    lr_max_diff: int = 1
    """Left–right consistency: a disparity d of the left image must agree within this with the
    right image's disparity at u − d [px at the matching scale]. OpenCV's ``disp12MaxDiff``
    (checked against the right disparities implied by the left winners — weak: on the
    simulated pairs it removed nothing) and, with ``right_matcher``, a second SGBM run from the
    right image. Negative disables both."""
    right_matcher: bool = False
    """Run SGBM on the mirrored pair too for the full left–right check (twice the time). On
    the simulated scenes the texture mask already removes what it would; for real images
    with occlusions and repetitive texture turn it on."""
    speckle_window: int = 100
    """Connected regions of similar disparity smaller than this are removed [px at the
    matching scale]; 0 disables speckle filtering."""
    speckle_range: int = 2
    """Disparity variation allowed within one such region [px at the matching scale]."""
    pre_filter_cap: int = 63
    """Clip of SGBM's x-derivative pre-filter (OpenCV's default range 1–63)."""
    mode: int = 2
    """``cv2.STEREO_SGBM_MODE_*``: 0 SGBM (single pass, 5 directions), 1 HH (8 directions,
    O(W·H·D) memory), 2 SGBM_3WAY, 3 HH4. On one core, grey, the rendered 640 × 480 default
    pair: 0 took 137 ms, 2 87 ms; both 99 % within 1 px of the true disparity, median error
    0.23 px (0) and 0.14 px (2); on the real Motorcycle pair the same share within 1 px.
    Earlier versions used 0; 3 takes twice as long as 0 with the same accuracy."""
    channels: str = "luminance"
    """What SGBM matches: ``luminance`` (one grey channel) or ``rgb`` (its cost summed over
    the three channels). On the rendered default pair (SGBM_3WAY, one core) grey took 87 ms
    against 127 ms in colour, with the same valid share and accuracy (99.3 / 99.2 % within
    1 px); on the real Motorcycle pair too (within 0.4 points)."""
    pad_left: bool = False
    """Pad both images on the left by the largest disparity before matching, so that the left
    image's first ≈ f·B/z_min columns (274 of 1024 px for the rx60 rig: there only floor),
    which SGBM never matches, get a depth where the point is in the right image too. Costs
    about a third more time."""
    min_texture: float = 2.0
    """A pixel is textured when its horizontal central difference (largest over the colour
    channels) is at least this [grey levels / px at the matching scale]: SGBM matches on the
    x-derivative, so edges parallel to the rows give it nothing."""
    texture_radius: int = 0
    """SGBM's depth is kept within this distance of a textured pixel [px at the matching
    scale]. 0: only at textured pixels — each px more widens the band of an object's depth
    on the floor around its silhouette (2: 18 % instead of 12 % of the measured pixels > 2 cm
    off; default scene, rx60 rig)."""
    foreground_radius: int = 0
    """At depth edges the planning world takes the nearer surface: each pixel gets the largest
    (nearest) kept disparity within this radius [px at the matching scale], and measured
    pixels that far around an object take its depth. Matching blurs an object's silhouette
    into the background behind it (its border pixels got the floor's depth and the ray marked
    the object's side free: the jaws of an EGA 1 beside a lying cup came down on it); this
    errs towards "not free" by about the blur. 0 (default): SGBM's depths as kept. Measured on
    20 pile rounds (seed 3, rx60): 2 px gave GSR 85 → 88 %, collisions 11 of 88 → 6 of 58
    attempts, but DR 60 → 46 % (the grasps beside objects no longer fit)."""
    span_max: int = 40
    """Depth is kept, too, between two textured pixels with a depth on the same row that are
    each at most this far away [px at the matching scale] and whose disparities agree within
    ``span_tolerance``: the interior of a flat face bounded by its own edges, given the linear
    interpolation of the two ends' disparities (a plane; SGBM's own fill is a staircase biased
    towards one edge, 3.5 instead of 1.9 mm median error on the objects). 0 disables. Longer
    spans bridge the floor between two objects at a similar depth."""
    span_tolerance: float = 0.03
    """Relative disparity (≈ depth) difference allowed between the two ends of a span; a slanted
    face whose two edges differ more stays empty inside."""


@dataclass(frozen=True)
class StereoParams:
    """All parameters of the ``stereo`` backend."""

    filter: FilterParams = field(default_factory=FilterParams)
    idim: IDimParams = field(default_factory=IDimParams)
    extract: ExtractParams = field(default_factory=ExtractParams)
    match: MatchParams = field(default_factory=MatchParams)
    recon: ReconParams = field(default_factory=ReconParams)
    group: GroupParams = field(default_factory=GroupParams)
    dense: DenseParams = field(default_factory=DenseParams)


_BOOLEANS = {"true": True, "yes": True, "on": True, "1": True,
             "false": False, "no": False, "off": False, "0": False}


_CHOICES = {"filter.channels": ("luminance", "rgb"), "dense.channels": ("luminance", "rgb"),
            "idim.noise": ("sensor", "median")}
"""The valid values of the string parameters."""


def _parse_value(key: str, kind: str, text: str) -> Any:
    def number(item: str) -> float:
        item = item.strip()
        scale = math.pi / 180.0 if item.endswith("deg") else 1.0
        return float(item.removesuffix("deg")) * scale

    try:
        if "None" in kind and text.strip().lower() == "none":
            return None
        if kind.startswith("bool"):
            word = text.strip().lower()
            if word not in _BOOLEANS:
                raise ValueError(word)
            return _BOOLEANS[word]
        if kind.startswith("tuple"):
            return tuple(number(x) for x in text.split(","))
        if kind.startswith("str"):
            word = text.strip().lower()
            if word not in _CHOICES.get(key, (word,)):
                raise InputError("--option", key, f"expected one of "
                                 f"{', '.join(_CHOICES[key])}, got {text!r}")
            return word
        if kind.startswith("int"):
            return int(text)
        return number(text)
    except ValueError:
        raise InputError("--option", key, f"expected {kind}, got {text!r}") from None


def parse_options(params: StereoParams, options: Mapping[str, str]) -> StereoParams:
    """``params`` with ``SECTION.FIELD=VALUE`` overrides (angles in rad, or with a ``deg``
    suffix; tuples comma-separated; ``none`` for optional values)."""
    sections = {f.name: getattr(params, f.name) for f in fields(params)}
    valid = sorted(f"{name}.{g.name}" for name, sec in sections.items() for g in fields(sec))
    changed: dict[str, dict[str, Any]] = {}
    for key, text in options.items():
        section, _, name = key.partition(".")
        kinds = {g.name: str(g.type) for g in fields(sections[section])} \
            if section in sections else {}
        if name not in kinds:
            raise InputError("--option", key, "unknown stereo parameter; valid: "
                             + ", ".join(valid))
        changed.setdefault(section, {})[name] = _parse_value(key, kinds[name], text)
    return replace(params, **{sec: replace(sections[sec], **kv) for sec, kv in changed.items()})
