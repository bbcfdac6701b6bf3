"""Grasp outcomes: the paper's sensed labels (§5.2), the simulator's ground truth beside them.

Sensed, from the hand alone (aperture a of the virtual fingers, "closed" and "open" within the
hand's tolerance of its limits):

- *unsuccessful*: a is at "fully closed" after closing (at "fully open" after opening, EGA 2);
- *unstable*: a between the limits after closing (opening) but at the limit after lifting;
- *successful*: a between the limits after closing (opening) and after lifting and holding;
- *collision*: the wrist wrench left what gravity alone predicts (tool, plus the payload once
  lifted) by more than the calibrated threshold; the robot stopped, backed off, went home.

An attempt that could not be executed (no IK solution, a diverging simulation) gets
``aborted`` — not one of the paper's labels — with the reason. Ground truth is read from the
simulator after the fact and never feeds the label.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from enum import StrEnum
from typing import Any

from ega.outcome import PAPER_LABELS, Outcome  # noqa: F401 (the one enum; re-exported)


class Truth(StrEnum):
    """Ground-truth class of an attempt, from the simulator.

    - ``held``: an object is off the surface and still in the hand after the hold;
    - ``slipped``: an object was between the fingers after closing (pressed from both sides
      along X_TCP) or rose while lifting, but is not held after the hold;
    - ``missed``: no object was between the fingers after closing and none rose;
    - ``collision``: the robot pressed on the surface, objects or itself (contact forces
      summing to more than :data:`TRUE_COLLISION_FORCE`) while moving to the grasp;
    - ``none``: nothing was executed.
    """

    HELD = "held"
    SLIPPED = "slipped"
    MISSED = "missed"
    COLLISION = "collision"
    NONE = "none"


TRUE_COLLISION_FORCE = 10.0
"""Sum of the contact normal forces of the robot on the surface, objects and itself during
the approach motions above which the ground truth says the robot collided [N] (a light touch
below it disturbs nothing)."""
LIFT_HEIGHT = 0.02
"""An object counts as lifted when its lowest point rose this far above where it rested [m]."""


@dataclass
class GroundTruth:
    """What the simulator says happened (never used to sense).

    Attributes:
        truth: the ground-truth class.
        lifted_object: name of the object held after the hold, or None.
        gripped_object: the object between the fingers after closing (pressed by the hand
            from both sides along X_TCP), or None.
        lift_height: largest rise of any object's lowest point during the lift and hold [m].
        in_drop_zone: the held object ended in the drop zone.
        moved_objects: objects that moved more than 1 cm or 10° during the attempt.
        max_contact_force: largest sum of the robot's contact normal forces (on surfaces,
            objects, itself) while approaching, before closing [N].
        surface_contact: the robot touched the floor or table at any time.
        self_contact: the robot touched itself at any time.
        carry_contact_force: largest sum of the contact normal forces on the carried object
            from other objects and the surfaces during the ``carry`` phase (up and across,
            not the ``lower`` onto the drop zone's heap) [N].
    """

    truth: Truth = Truth.NONE
    lifted_object: str | None = None
    gripped_object: str | None = None
    lift_height: float = 0.0
    in_drop_zone: bool = False
    moved_objects: list[str] = field(default_factory=list)
    max_contact_force: float = 0.0
    surface_contact: bool = False
    self_contact: bool = False
    carry_contact_force: float = 0.0


@dataclass
class AttemptResult:
    """One executed grasp attempt.

    Attributes:
        label: the sensed :class:`Outcome`.
        ground_truth: the simulator's view.
        apertures: aperture [m] at named moments: ``start``, ``preshape``, ``closed``,
            ``lifted``, ``held``, ``released``.
        ft_residual_max: largest force [N] and torque [N·m] residual per monitored phase.
        timings: simulated seconds per phase (``wall`` holds wall-clock seconds per phase,
            and ``carry_plan``: building the carry's planning world and planning in it).
        reason: one line: why this label (or why aborted).
        phase: the phase the attempt ended in (where a collision or abort happened).
        speed_ratio: largest arm joint speed over its limit seen during the attempt (≤ 1).
    """

    label: Outcome
    ground_truth: GroundTruth
    apertures: dict[str, float] = field(default_factory=dict)
    ft_residual_max: dict[str, tuple[float, float]] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    wall: dict[str, float] = field(default_factory=dict)
    reason: str = ""
    phase: str = ""
    speed_ratio: float = 0.0

    @property
    def sim_time(self) -> float:
        """Total simulated time [s]."""
        return float(sum(self.timings.values()))

    @property
    def wall_time(self) -> float:
        """Total wall-clock time [s]."""
        return float(sum(self.wall.values()))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        d = asdict(self)
        d["label"] = self.label.value
        d["ground_truth"]["truth"] = self.ground_truth.truth.value
        d["ft_residual_max"] = {k: list(v) for k, v in self.ft_residual_max.items()}
        return d


def sensed_after_close(aperture: float, limit: float, tolerance: float) -> bool:
    """True when the fingers stopped between the limits (something is between them):
    ``limit`` is the closed aperture after closing, the open one after opening [m]."""
    return abs(aperture - limit) > tolerance
