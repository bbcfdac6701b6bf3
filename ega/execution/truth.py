"""Ground truth of an attempt, read from the simulator beside the sensed label (never for it)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ega.execution.motion import StepStats
from ega.execution.outcome import (
    LIFT_HEIGHT,
    TRUE_COLLISION_FORCE,
    GroundTruth,
    Truth,
)
from ega.execution.robot import SimRobot
from ega.sim.embodiment import in_drop_zone

APPROACH_PHASES = frozenset({"to_approach", "approach"})
"""Phases in which a robot contact counts as a true collision."""
CARRY_PHASES = frozenset({"carry"})
"""Phases in which the held object's contacts are tracked (not ``lower``: there it is set
down on the drop zone's heap)."""
MOVED_DISTANCE = 0.01
"""An object moved when its origin shifted more than this [m] ..."""
MOVED_ANGLE = np.radians(10.0)
"""... or it turned more than this [rad]."""


class TruthTracker:
    """Follows the objects through one attempt (see :class:`GroundTruth`)."""

    def __init__(self, robot: SimRobot) -> None:
        self.robot = robot
        self.objects = robot.world.objects
        self.start = [o.pose() for o in self.objects]
        self.max_rise = 0.0
        self.lifting = False
        self.executed = False
        self.contact_force = 0.0
        self.surface_contact = False
        self.self_contact = False
        self.held: int | None = None
        self.gripped: str | None = None
        self.carry_contact_force = 0.0

    def add(self, phase: str, stats: StepStats) -> None:
        """Take a finished phase's contact bookkeeping into account."""
        self.executed |= phase != "home"  # an abort only goes home
        self.surface_contact |= stats.surface_contact
        self.self_contact |= stats.self_contact
        if phase in APPROACH_PHASES:
            self.contact_force = max(self.contact_force, stats.contact_force)
        if phase in CARRY_PHASES:
            self.carry_contact_force = max(self.carry_contact_force,
                                           stats.payload_contact_force)

    def rises(self) -> np.ndarray:
        """(n_objects,) rise of each object's origin since the start [m]."""
        return np.array([o.pose()[2, 3] - s[2, 3] for o, s in zip(self.objects, self.start,
                                                                  strict=True)])

    def sample(self) -> None:
        """Called by the motion runner every few steps."""
        if self.lifting and self.objects:
            self.max_rise = max(self.max_rise, float(self.rises().max()))

    def after_close(self) -> None:
        """The fingers have closed (opened): which object is held between them now — pressed
        from both sides along X_TCP, the line between the virtual fingers."""
        import mujoco

        world = self.robot.world
        d, m, tool = world.data, world.model, self.robot.tool_geom_ids
        mujoco.mj_forward(m, d)  # contacts of the current positions (no dynamics)
        x = self.robot.tcp_pose()[:3, 0]
        sides: dict[str, set[int]] = {}
        c = d.contact
        for g1, g2, frame in zip(c.geom1[:d.ncon], c.geom2[:d.ncon], c.frame[:d.ncon],
                                 strict=True):
            if g1 not in tool and g2 not in tool:
                continue
            normal = frame[:3] if g1 in tool else -frame[:3]  # from the hand into the object
            obj = world.object_of_geom(int(g2 if g1 in tool else g1))
            along = float(normal @ x)
            if obj is not None and abs(along) > 0.5:
                sides.setdefault(obj.name, set()).add(1 if along > 0 else -1)
        held = [name for name, s in sides.items() if len(s) == 2]
        self.gripped = held[0] if held else None

    def start_lift(self) -> None:
        """The lift begins: track how high objects rise."""
        self.lifting = True

    def end_hold(self) -> None:
        """The hold is over: which object (if any) is up in the hand now."""
        self.sample()
        self.lifting = False
        if self.objects:
            r = self.rises()
            k = int(np.argmax(r))
            self.held = k if r[k] >= LIFT_HEIGHT else None

    def carried_geoms(self) -> NDArray[np.bool_] | None:
        """(ngeom,) the geoms of the object held after the hold, or None."""
        if self.held is None:
            return None
        mask = np.zeros(self.robot.world.model.ngeom, dtype=bool)
        mask[list(self.objects[self.held].geom_ids)] = True
        return mask

    def end(self) -> None:
        """The attempt is over (the robot is home)."""
        self.lifting = False

    def result(self) -> GroundTruth:
        """The ground truth now."""
        moved = []
        for o, T0 in zip(self.objects, self.start, strict=True):
            T = o.pose()
            c = (np.trace(T0[:3, :3].T @ T[:3, :3]) - 1.0) / 2.0
            if np.linalg.norm(T[:3, 3] - T0[:3, 3]) > MOVED_DISTANCE or \
                    np.arccos(np.clip(c, -1.0, 1.0)) > MOVED_ANGLE:
                moved.append(o.name)
        gt = GroundTruth(moved_objects=moved, gripped_object=self.gripped,
                         lift_height=self.max_rise,
                         max_contact_force=self.contact_force,
                         surface_contact=self.surface_contact,
                         self_contact=self.self_contact,
                         carry_contact_force=self.carry_contact_force)
        if self.held is not None:
            obj = self.objects[self.held]
            gt.lifted_object = obj.name
            zone = self.robot.interface.drop_zone
            p = obj.pose()[:3, 3]
            gt.in_drop_zone = bool(in_drop_zone(p, zone)[0])
        if not self.executed:
            gt.truth = Truth.NONE
        elif self.contact_force > TRUE_COLLISION_FORCE:
            gt.truth = Truth.COLLISION
        elif self.held is not None:
            gt.truth = Truth.HELD
        elif self.max_rise >= LIFT_HEIGHT or self.gripped is not None:
            gt.truth = Truth.SLIPPED
        else:
            gt.truth = Truth.MISSED
        return gt
