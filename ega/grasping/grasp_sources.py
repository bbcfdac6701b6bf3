"""Where a run's grasp candidates come from (``RunConfig.grasp_source``, ``ega bench``).

A grasp source turns one capture and the vision backend's primitives into the embodiment's
candidate grasps, with the counts stored beside the capture (``captures.counts``). The same
ranker, filters, executor and memory then run on them, so baselines are compared in one
harness:

- ``ega`` — the paper's elementary grasping actions (DESIGN §3): primitives → similar contour
  pairs → EGA 1–4 → ``embodiment.realise``.
- ``antipodal`` — a non-EGA baseline (:mod:`ega.grasping.antipodal`): antipodal point pairs on a
  point cloud; ``antipodal:left`` uses the left depth image instead of multi-view rays. Its grasps
  carry ``ega = 0``; rank them with ``proposed`` to keep their antipodality order.

Also registers the ranker ``proposed``: keep the grasp source's own order.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.geometry.oppositions import Oppositions
from ega.geometry.params import ENCOMPASS_LIFTS, ENCOMPASS_TILTS, EgaParams, RelationParams
from ega.plugins.hookspecs import hookimpl
from ega.plugins.registry import Registry
from ega.primitives import PrimitiveSet
from ega.specs import (  # noqa: F401 (Proposal, GraspSource: re-exported)
    Capture,
    GraspSource,
    GraspSourceSpec,
    Proposal,
    RankerSpec,
    RankingContext,
)

GRASP_SOURCES: dict[str, str] = {
    "ega": "EGA 1–4 from co-planar, co-coloured contour pairs (options after ':', comma "
           "separated: middle = the paper's parents, the middle of each contour; rgb = the "
           "paper's colour distance; upright = EGA 1 only along −n_p; deep = EGA 1 only with "
           "the pads' middle at the edges; unrolled = no EGA 1 rolled on round bodies; the "
           "paper's: ega:middle,rgb,upright,deep,unrolled)",
    "antipodal": "antipodal point pairs on a point cloud (non-EGA baseline; "
                 "antipodal:left = depth image)",
}
"""Name → one-line summary."""


TILT_CHOICES: dict[str, tuple[float, ...]] = {"tilted": ENCOMPASS_TILTS, "upright": ()}
"""``ega`` options for :attr:`ega.geometry.params.EgaParams.encompass_tilts`."""
LIFT_CHOICES: dict[str, tuple[float, ...]] = {"lifted": ENCOMPASS_LIFTS, "deep": ()}
"""``ega`` options for :attr:`ega.geometry.params.EgaParams.encompass_lifts`."""
ROLL_CHOICES: dict[str, bool] = {"rolled": True, "unrolled": False}
"""``ega`` options for :attr:`ega.geometry.params.EgaParams.roll_round`."""


@dataclass(eq=False)
class EgaSource:
    """The paper's hypotheses, realised by the embodiment."""

    embodiment: Any
    ega_params: EgaParams
    name: str = "ega"
    relation_params: RelationParams = field(default_factory=RelationParams)

    def propose(self, capture: Capture, primitives: PrimitiveSet) -> Proposal:
        """EGA 1–4 of the primitives' similar contour pairs, realised for the hand."""
        from ega.geometry.hypotheses import generate

        hyps = generate(primitives, self.relation_params, ega_params=self.ega_params)
        return Proposal(self.embodiment.realise(hyps.oppositions), hyps.counts, hyps.relations)


@dataclass(eq=False)
class AntipodalSource:
    """Antipodal point-pair grasps (:mod:`ega.grasping.antipodal`), realised as closing grasps by
    the embodiment and labelled ``ega = 0``."""

    embodiment: Any
    params: Any
    rng: np.random.Generator
    name: str = "antipodal"

    def propose(self, capture: Capture, primitives: PrimitiveSet) -> Proposal:
        """Grasps on the capture's point cloud inside the embodiment's workspace, best first."""
        from ega.grasping.antipodal import NOT_EGA, antipodal_grasps, point_cloud

        cloud = point_cloud(capture, self.embodiment.workspace, self.params)
        caps = self.embodiment.capabilities
        core, pairs = antipodal_grasps(cloud, caps.max_aperture, self.params, self.rng)
        hand = self.embodiment.realise(core)
        hand = Oppositions(**{**hand.__dict__, "ega": np.full(len(hand), NOT_EGA, np.int8)})
        return Proposal(hand, {"points": len(cloud), "antipodal_pairs": pairs,
                               "hypotheses": len(hand)})


def make_grasp_source(value: str, embodiment: Any, ega_params: EgaParams,
                      seed: int = 0) -> GraspSource:
    """The registered grasp source a config value names, ``NAME`` or ``NAME:ARGUMENT``
    (``ega``, ``ega:middle,rgb``, ``antipodal:left``, a plugin's): an unknown name is an
    :class:`~ega.errors.UnknownNameError` listing the registered ones."""
    from ega.plugins.manager import get_plugin_manager

    name, _, argument = value.partition(":")
    spec = get_plugin_manager().grasp_sources.get(name)
    return spec.factory(argument or None, embodiment, ega_params, seed)


def contour_pair_source(argument: str | None, embodiment: Any, ega_params: EgaParams,
               seed: int = 0) -> EgaSource:
    """The paper's source with optional comma-separated options — the parents (``facing``,
    the default, or ``middle``; :attr:`ega.geometry.params.EgaParams.parents`), the colour
    model (``shading``, the default, or ``rgb``; :attr:`ega.geometry.params.RelationParams.
    colour_model`) and the EGA 1 approaches (``tilted``, the default, or ``upright``;
    :attr:`ega.geometry.params.EgaParams.encompass_tilts`) and their depth (``lifted``, the
    default, or ``deep``; :attr:`ega.geometry.params.EgaParams.encompass_lifts`) and on
    round bodies (``rolled``, the default, or ``unrolled``; :attr:`ega.geometry.params.
    EgaParams.roll_round`), e.g. ``ega:middle,rgb,upright,deep,unrolled`` (the paper's)."""
    from ega.errors import EgaError
    from ega.geometry.params import PARENT_CHOICES
    from ega.geometry.relations import COLOUR_MODELS

    relation_params = RelationParams()
    for option in filter(None, (argument or "").split(",")):
        if option in PARENT_CHOICES:
            ega_params = replace(ega_params, parents=option)
        elif option in COLOUR_MODELS:
            relation_params = replace(relation_params, colour_model=option)
        elif option in TILT_CHOICES:
            ega_params = replace(ega_params, encompass_tilts=TILT_CHOICES[option])
        elif option in LIFT_CHOICES:
            ega_params = replace(ega_params, encompass_lifts=LIFT_CHOICES[option])
        elif option in ROLL_CHOICES:
            ega_params = replace(ega_params, roll_round=ROLL_CHOICES[option])
        else:
            valid = ", ".join(map(repr, [*PARENT_CHOICES, *COLOUR_MODELS, *TILT_CHOICES,
                                         *LIFT_CHOICES, *ROLL_CHOICES]))
            raise EgaError(f"grasp source 'ega' takes options {valid} (comma separated), "
                           f"got {option!r}")
    name = "ega" + (f":{argument}" if argument else "")
    return EgaSource(embodiment, ega_params, name=name, relation_params=relation_params)


def antipodal_source(argument: str | None, embodiment: Any, ega_params: EgaParams,
                     seed: int = 0) -> AntipodalSource:
    """The antipodal baseline: ``antipodal`` (multi-view rays) or ``antipodal:left`` (the
    left depth image)."""
    from ega.errors import EgaError
    from ega.grasping.antipodal import AntipodalParams

    params = AntipodalParams()
    if argument:
        if argument not in ("left", "multi"):
            raise EgaError(f"grasp source 'antipodal' takes 'left' or 'multi', got "
                           f"{argument!r}")
        params = replace(params, views=argument)
    return AntipodalSource(embodiment, params, np.random.default_rng([seed, 7]))


@hookimpl
def ega_register_grasp_sources(register: Registry[GraspSourceSpec]) -> None:
    """The paper's ``ega`` and the ``antipodal`` baseline."""
    register.add(GraspSourceSpec("ega", GRASP_SOURCES["ega"], contour_pair_source))
    register.add(GraspSourceSpec("antipodal", GRASP_SOURCES["antipodal"], antipodal_source))


@dataclass(frozen=True)
class ProposedRanker:
    """Keeps the grasp source's order (score = −index): for sources that rank themselves."""

    name: str = "proposed"

    def score(self, grasps: Oppositions, context: RankingContext) -> NDArray[np.float64]:
        """(N,) −0, −1, −2, ...: the first proposed grasp first."""
        return -np.arange(len(grasps), dtype=float)


def _proposed(argument: str | None) -> ProposedRanker:
    if argument:
        from ega.errors import EgaError

        raise EgaError(f"ranker 'proposed' takes no argument, got {argument!r}")
    return ProposedRanker()


@hookimpl
def ega_register_rankers(register: Registry[RankerSpec]) -> None:
    """The ``proposed`` ranker."""
    register.add(RankerSpec("proposed", "the grasp source's own order (antipodal: best "
                                        "antipodality first)", _proposed))
