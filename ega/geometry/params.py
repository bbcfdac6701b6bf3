"""Every threshold of the hypothesis stage, named and documented, with DESIGN's defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any


@dataclass(frozen=True)
class RelationParams:
    """Thresholds of the relations between primitives and contours (paper §3.3, DESIGN §5.1)."""

    coplanarity_max_angle: float = math.radians(10.0)
    """β_max [rad]: primitives are co-planar when |cop| ≥ cos β_max."""
    coplanarity_sigma_factor: float = 2.0
    """k of the uncertainty-aware rule (notes §10.1): when the primitives carry
    ``direction_sigma``, a pair is co-planar when β < max(β_max, min(k·σ_β, β_cap))."""
    coplanarity_max_angle_uncertain: float = math.radians(25.0)
    """β_cap [rad]: the uncertainty-aware rule never accepts a larger angle, however uncertain
    the pair (a pair whose σ_β is that large carries no plane information)."""
    cocolour_min: float = 0.85
    """Primitives are co-colour when coc = 1 − d_c ≥ this (d_c the RGB distance / √3)."""
    colour_model: str = "shading"
    """How d_c compares colours: ``shading`` (shading-invariant, so the lit and the shaded side
    of one curved object are co-colour) or ``rgb`` (the paper's;
    :data:`ega.geometry.relations.COLOUR_MODELS`)."""
    contour_pass_fraction: float = 0.7
    """Contours are co-planar (co-colour) when at least this fraction of their associations is."""
    min_associations: int = 3
    """A contour pair needs at least this many non-degenerate associations to be judged (fewer
    only when its shorter contour cannot give that many: two per primitive, both directions)."""
    association_offset_spacings: float = 0.75
    """An association (a in A, b in B) is kept when b lies within this many of B's primitive
    spacings of the line through X_a perpendicular to Θ_a [spacings]. Where B spans that line
    its nearest primitive is within half a spacing; 0.75 allows for uneven sampling without
    associating primitives beyond B's end."""
    association_single_offset: float = 0.005
    """The tolerance for a contour of one primitive, which has no spacing [m]."""

    @property
    def cop_min(self) -> float:
        """cos β_max: the smallest |cop| that counts as co-planar."""
        return math.cos(self.coplanarity_max_angle)


ENCOMPASS_TILTS = tuple(math.radians(a) for a in (20.0, -20.0, 40.0, -40.0))
"""The default :attr:`EgaParams.encompass_tilts` [rad]."""
ENCOMPASS_LIFTS = (0.3, 0.6)
"""The default :attr:`EgaParams.encompass_lifts` (fractions of the grasp depth)."""


@dataclass(frozen=True)
class EgaParams:
    """Parameters of the four elementary grasping actions (paper §4.1, DESIGN §5.3)."""

    max_aperture: float = 0.068
    """d_max [m]: the largest opening of the (virtual) fingers; PG70 default."""
    pinch_aperture: float = 0.03
    """Initial opening for the pinch grasps EGA 3 and 4 [m]."""
    encompass_clearance: float = 0.02
    """EGA 1 opens to min(d_p + this, d_max), so the fingers pass outside the edges [m]."""
    encompass_min_clearance: float = 0.006
    """EGA 1 needs d_p + this ≤ d_max [m]: with less, the fingers come down on the edges
    themselves rather than beside them (a 66 mm chord of a bowl's rim in a 68 mm hand) and the
    contact exemptions of the room and tool checks cannot tell it. 0: the paper's d_p < d_max."""
    orthogonality_max: float = 0.3
    """C of constraint (3): EGA 1 and 2 need |Θ_i·D| < C and |Θ_j·D| < C."""
    ega_types: frozenset[int] = frozenset({1, 2, 3, 4})
    """Which EGA types to generate."""
    grasp_depth: float = 0.0
    """The hand's distance from the fingertips back to the TCP along Z_TCP [m]
    (:attr:`ega.specs.GraspCapabilities.grasp_depth`): the scale of ``encompass_lifts``."""
    encompass_lifts: tuple[float, ...] = ENCOMPASS_LIFTS
    """Extra EGA 1 per opposition (and per tilt) with the TCP drawn back along Z_TCP by each of
    these fractions of ``grasp_depth``: a shallower grasp, the fingertips that much above the
    edges' plane less deep, so they stay off the table under a low object and a neighbour's
    side beside it, while the pads still span the edges. Empty (grasp source option
    ``upright``): the paper's, the pads' middle at the edges."""
    roll_round: bool = True
    """Also make EGA 1 rolled about the edges' direction to approach from as far above as that
    allows, for parent pairs on a *round* body (:attr:`round_bulge`): the silhouettes of a
    lying bar or can span a plane facing the camera, so the paper's EGA 1 closes along a line
    leaning towards the table; on a round cross-section every diameter is an opposition, and
    the rolled one closes level across it. Needs the seen surface (the primitives'
    ``surface``); off (grasp source option ``unrolled``): the paper's."""
    round_bulge: float = 0.5
    """A parent pair is on a round body when the seen surface at the pair's middle lies in
    front of the pair's plane, towards the camera, by at least this fraction of d_p/2 (a
    cylinder's silhouettes: its radius, 1; a flat face: 0; an opening between two rims:
    negative)."""
    encompass_tilts: tuple[float, ...] = ENCOMPASS_TILTS
    """Extra EGA 1 per opposition with the approach tilted by each of these angles about X_TCP
    (the closing axis) [rad]: the pads still face the two edges, the hand leans along them,
    away from a neighbour at one end. Empty (grasp source option ``upright``): the paper's,
    Z_TCP = −n_p only."""
    parents: str = "facing"
    """Which primitive of each contour of a similar pair is its parent: ``facing`` — the
    facing pair in the middle of the stretch where the two contours face each other (they
    are opposite each other by construction, so a pair whose contours were cut unequally by an
    occlusion still gives EGA 1 and 2); ``middle`` — the middle primitive of each whole
    contour, as the paper (§4.1) chose."""
    parents_per_pair: int = 3
    """With ``facing`` parents: up to this many parent pairs per similar contour pair, spread
    along the stretch where the contours face each other (the middle first), so a neighbour
    that blocks one place, or one roll of the hand across a rim, does not block them all."""
    parent_spacing: float = 0.010
    """With ``facing`` parents: the least distance between two parents taken on one contour
    [m] (a short stretch gives one)."""

    @classmethod
    def for_hand(cls, capabilities: Any, **values: Any) -> EgaParams:
        """The parameters for a hand's :class:`~ega.specs.GraspCapabilities` (its apertures,
        EGA types and grasp depth), with ``values`` replaced."""
        return cls(**{"max_aperture": capabilities.max_aperture,
                      "pinch_aperture": capabilities.pinch_aperture,
                      "ega_types": frozenset(capabilities.ega_types),
                      "grasp_depth": capabilities.grasp_depth, **values})

    def __post_init__(self) -> None:
        if not all(0.0 <= f < 1.0 for f in self.encompass_lifts):
            raise ValueError(f"encompass_lifts are fractions of the grasp depth in [0, 1), got "
                             f"{self.encompass_lifts}")
        if self.parents not in PARENT_CHOICES:
            from ega.errors import UnknownNameError

            raise UnknownNameError("parent choice", self.parents, PARENT_CHOICES)


PARENT_CHOICES = {
    "facing": "the middle of the stretch where the two contours face each other",
    "middle": "the middle primitive of each contour (the paper's)",
}


def override(params: Any, values: dict[str, Any], source: str = "parameters") -> Any:
    """A copy of a params dataclass with ``values`` replaced; unknown keys list the valid ones."""
    from ega.errors import InputError

    valid = {f.name for f in fields(params)}
    for key in values:
        if key not in valid:
            raise InputError(source, key, f"unknown parameter; valid: {', '.join(sorted(valid))}")
    return replace(params, **values)
