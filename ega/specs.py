"""What plugins register: embodiments, vision backends and rankers, and the interfaces they give.

A plugin registers a *spec* (name, one-line summary, factory); the factory builds the object on
first use, so listing plugins never imports a heavy model.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from collections.abc import Mapping

    from ega.camera import StereoCalibration
    from ega.geometry.oppositions import Oppositions
    from ega.primitives import PrimitiveSet
    from ega.timing import StageTimer


# --- embodiments --------------------------------------------------------------------------------


@dataclass(frozen=True)
class GraspCapabilities:
    """What a hand can do, in the core's terms of two virtual fingers.

    Attributes:
        ega_types: the EGA types (1–4) it performs.
        max_aperture: d_max, the widest opening of its virtual fingers [m].
        pinch_aperture: initial opening for EGA 3 and 4 [m].
        grasp_depth: distance from the fingertips back to the TCP along Z_TCP [m].
        approach_distance: how far back along Z_TCP the approach pose lies [m].
        symmetric: True when X_TCP and −X_TCP are the same grasp (a parallel gripper).
    """

    ega_types: frozenset[int]
    max_aperture: float
    pinch_aperture: float
    grasp_depth: float
    approach_distance: float
    symmetric: bool = True

    def __post_init__(self) -> None:
        from ega.errors import RegistrationError

        def fail(name: str, expected: str, got: object) -> None:
            raise RegistrationError(f"GraspCapabilities.{name}: expected {expected}, got "
                                    f"{got!r}")

        types = self.ega_types
        if not isinstance(types, (set, frozenset)) or not types or \
                not all(isinstance(t, int) and 1 <= t <= 4 for t in types):
            fail("ega_types", "a non-empty set of EGA types 1-4", types)
        for name, lo, hi in (("max_aperture", 1e-3, 1.0), ("pinch_aperture", 0.0, 1.0),
                             ("grasp_depth", 0.0, 0.5), ("approach_distance", 0.0, 1.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or \
                    not (math.isfinite(v) and lo <= v <= hi):
                fail(name, f"a length in [{lo:g}, {hi:g}] m", v)
        if self.pinch_aperture > self.max_aperture:
            fail("pinch_aperture", f"at most max_aperture ({self.max_aperture:g} m)",
                 self.pinch_aperture)
        if not isinstance(self.symmetric, bool):
            fail("symmetric", "True or False", self.symmetric)

    def as_metadata(self) -> dict[str, Any]:
        """Plain values for an :class:`EmbodimentSpec`'s ``metadata`` (listing without building
        the embodiment)."""
        return {"ega_types": sorted(self.ega_types), "max_aperture": self.max_aperture,
                "pinch_aperture": self.pinch_aperture, "grasp_depth": self.grasp_depth,
                "approach_distance": self.approach_distance, "symmetric": self.symmetric}


@runtime_checkable
class Embodiment(Protocol):
    """A robot and its hand, seen through two virtual fingers."""

    name: str

    @property
    def capabilities(self) -> GraspCapabilities:
        """What the hand can do (apertures, EGA types, approach distance)."""
        ...

    def realise(self, oppositions: Oppositions) -> Oppositions:
        """This hand's grasps for the core's oppositions (``source`` names the opposition each
        came from); may return several per opposition, or none for a type it cannot do."""
        ...


@dataclass(frozen=True)
class EmbodimentSpec:
    """Registered by ``ega_register_embodiments``; ``factory()`` builds the embodiment."""

    name: str
    summary: str
    factory: Callable[[], Embodiment]
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)


# --- vision backends ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Capture:
    """One look at the scene.

    Attributes:
        left, right: (H, W, 3) uint8 RGB images (None for a backend that needs none).
        calibration: the stereo calibration of the pair.
        depth: optional (H, W) ground-truth depth of the left view [m] (simulation only).
        segmentation: optional (H, W) ground-truth geom ids of the left view (simulation only).
        world: optional simulator handle, for backends that read the simulator (``oracle``).
        workspace: optional (2, 3) box [[min], [max]] [m, world frame] that the robot works
            in and maps; a backend may search only the depths it spans (the stereo backend's
            disparity range). None: unknown (the full range).
    """

    left: NDArray[np.uint8] | None
    right: NDArray[np.uint8] | None
    calibration: StereoCalibration
    depth: NDArray[np.float32] | None = None
    segmentation: NDArray[np.int32] | None = None
    world: Any = None
    workspace: NDArray[np.float64] | None = None


@runtime_checkable
class VisionBackend(Protocol):
    """Turns a capture into 3D edge primitives in the world frame."""

    name: str

    def perceive(self, capture: Capture, timer: StageTimer | None = None) -> PrimitiveSet:
        """3D primitives and contours of ``capture`` (world frame, colour sides as the format);
        the seconds of its stages go into ``timer`` when given (``ega perceive`` prints
        them)."""
        ...


@runtime_checkable
class ConfigurableBackend(Protocol):
    """Optional: a backend that takes ``-o KEY=VALUE`` options (``ega perceive``)."""

    def with_options(self, options: Mapping[str, str]) -> VisionBackend:
        """The same backend with its parameters overridden from strings; bad keys or values
        raise :class:`~ega.errors.InputError` naming them."""
        ...


@runtime_checkable
class SeededBackend(Protocol):
    """Optional: a backend with randomness (simulated noise) that a run seeds."""

    def with_seed(self, seed: int) -> VisionBackend:
        """The same backend drawing its noise from ``seed``."""
        ...


@runtime_checkable
class DebugViewsBackend(Protocol):
    """Optional: a backend with debug images of its own (``ega perceive --debug-dir``); others
    get the core's :func:`ega.viz.images.primitive_views`."""

    def perceive_debug(self, capture: Capture, timer: StageTimer | None = None
                       ) -> tuple[PrimitiveSet, dict[str, NDArray[np.uint8]]]:
        """:meth:`VisionBackend.perceive` and named BGR uint8 images."""
        ...


@dataclass(frozen=True)
class VisionBackendSpec:
    """Registered by ``ega_register_vision_backends``; ``factory()`` builds the backend."""

    name: str
    summary: str
    factory: Callable[[], VisionBackend]
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)


# --- grasp sources ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Proposal:
    """One capture's candidates from a grasp source.

    Attributes:
        grasps: the embodiment's grasps, in the source's order (best first where it has one).
        counts: what the source counted (stored in ``captures.counts``; Table 2 for ``ega``).
        relations: the contour relations the source computed (:class:`ega.geometry.contours.
            ContourRelations`), reused for the faces of the planning world; None if it has
            none.
    """

    grasps: Oppositions
    counts: dict[str, int]
    relations: Any = None


@runtime_checkable
class GraspSource(Protocol):
    """Candidate grasps of one capture (``RunConfig.grasp_source``)."""

    @property
    def name(self) -> str:
        """The config value that named it."""
        ...

    def propose(self, capture: Capture, primitives: PrimitiveSet) -> Proposal:
        """The embodiment's candidate grasps for ``capture``."""
        ...


@dataclass(frozen=True)
class GraspSourceSpec:
    """Registered by ``ega_register_grasp_sources``. ``factory(argument, embodiment,
    ega_params, seed)`` builds the source: ``argument`` is what follows ``NAME:`` in the config
    value (None without one; a bad one raises :class:`~ega.errors.EgaError` naming the valid
    ones), ``ega_params`` the hand's thresholds (:meth:`ega.geometry.params.EgaParams.
    for_hand`), ``seed`` the run's."""

    name: str
    summary: str
    factory: Callable[[str | None, Embodiment, Any, int], GraspSource]
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)


# --- rankers ------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RankingContext:
    """What a ranker may know besides the grasps.

    Attributes:
        camera_position: (3,) the (left) camera centre [m].
        optical_axis: (3,) unit optical axis, if known.
        rng: random generator (seeded by the run).
    """

    camera_position: NDArray[np.float64]
    optical_axis: NDArray[np.float64] | None = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))


@runtime_checkable
class Ranker(Protocol):
    """Scores grasps; higher is tried first."""

    @property
    def name(self) -> str: ...  # read-only: the built-in rankers are frozen dataclasses

    def score(self, grasps: Oppositions, context: RankingContext) -> NDArray[np.float64]:
        """(N,) scores of the N grasps."""
        ...


@dataclass(frozen=True)
class RankerSpec:
    """Registered by ``ega_register_rankers``.

    ``factory(argument)`` builds the ranker; ``argument`` is what follows ``:`` in the CLI value
    (``learned:MODEL.npz`` → ``"MODEL.npz"``), or None.
    """

    name: str
    summary: str
    factory: Callable[[str | None], Ranker]
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)
