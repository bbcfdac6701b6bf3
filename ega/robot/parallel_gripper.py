"""A generic two-finger parallel gripper as a link tree, to put on an arm-only URDF.

:class:`ParallelGripper` holds the gripper's numbers (opening, force, finger and palm sizes,
masses); :meth:`ParallelGripper.tree` gives it as an :mod:`ega.robot.description` tree whose
root is mounted on an arm's tip link (the flange). Frames (DESIGN §4, conventions.md):

- the palm's frame is the mounting face: z out of the flange, x the finger axis;
- VF1 = the ``+x`` finger, VF2 = the ``-x`` finger; each slides 0 (closed: the pads touch) …
  ``max_aperture / 2`` [m]; the aperture is the sum of the two finger positions;
- the TCP link ``tcp``: between the pads, in the middle of their length, axes parallel to the
  palm's (Z_TCP along the fingers, X_TCP from VF2 to VF1), so ``grasp_depth`` is half a pad.

numpy only: nothing here imports a simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

from ega.robot.description.tree import IDENTITY, Geom, Joint, Link, Rotation, Vec3
from ega.specs import GraspCapabilities

MATERIALS = {"gripper_body": (0.55, 0.60, 0.68, 1.0), "gripper_pad": (0.08, 0.08, 0.08, 1.0)}
"""The gripper's colours (URDF materials; MuJoCo's importer ignores them)."""
PAD_THICKNESS = 0.004
"""Thickness of a finger pad across the finger axis [m]."""


@dataclass(frozen=True)
class ParallelGripper:
    """A generic parallel gripper (a Schunk-PG70-like box with two sliding fingers).

    Attributes:
        max_aperture: the widest opening between the pads [m] (``ega new --stroke``).
        grip_force: the constant force of each finger once blocked [N].
        finger_speed: each finger's speed under that force [m/s].
        palm: (x, y, z) full extents of the palm box [m]; x is widened to fit the open
            fingers.
        finger: (thickness x, width y, length z) of each finger [m].
        pad_length: length of the pads at the fingertips along z [m].
        palm_mass, finger_mass: [kg].
        pinch_aperture: initial opening for EGA 3 and 4 [m].
        approach_distance: the approach pose's offset back along Z_TCP [m].
        prefix: prefix of the gripper's link and joint names (``tcp`` has none).
    """

    max_aperture: float = 0.08
    grip_force: float = 40.0
    finger_speed: float = 0.05
    palm: Vec3 = (0.04, 0.06, 0.05)
    finger: Vec3 = (0.012, 0.022, 0.07)
    pad_length: float = 0.025
    palm_mass: float = 0.6
    finger_mass: float = 0.06
    pinch_aperture: float = 0.03
    approach_distance: float = 0.10
    prefix: str = "gripper_"

    @property
    def stroke(self) -> float:
        """How far each finger slides [m]."""
        return self.max_aperture / 2

    @property
    def root_link(self) -> str:
        """The palm: the F/T sensor's frame and the root of the tool."""
        return f"{self.prefix}palm"

    @property
    def finger_links(self) -> tuple[str, str]:
        """(VF1 on +x, VF2 on -x)."""
        return f"{self.prefix}finger_left", f"{self.prefix}finger_right"

    @property
    def finger_joints(self) -> tuple[str, str]:
        """The two prismatic joints; the second mimics the first."""
        return f"{self.prefix}finger_left_joint", f"{self.prefix}finger_right_joint"

    @property
    def mount_joint(self) -> str:
        """The fixed joint from the arm's tip link to the palm."""
        return f"{self.prefix}mount"

    @property
    def tcp_height(self) -> float:
        """The TCP along z from the mounting face [m]: the middle of the pads."""
        return self.palm[2] + self.finger[2] - self.pad_length / 2

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every link the gripper adds (the palm, the fingers, ``tcp``)."""
        return (self.root_link, *self.finger_links, "tcp")

    def capabilities(self) -> GraspCapabilities:
        """EGA 1–4, symmetric; the grasp depth is half a pad."""
        return GraspCapabilities(
            ega_types=frozenset({1, 2, 3, 4}), max_aperture=self.max_aperture,
            pinch_aperture=min(self.pinch_aperture, self.max_aperture),
            grasp_depth=self.pad_length / 2, approach_distance=self.approach_distance,
            symmetric=True)

    def _finger(self, side: str) -> Link:
        s = 1.0 if side == "left" else -1.0
        tx, ty, tz = self.finger
        geoms = (Geom.box((tx, ty, tz), (s * (PAD_THICKNESS + tx / 2), 0.0, tz / 2),
                          "gripper_body"),
                 Geom.box((PAD_THICKNESS, ty, self.pad_length),
                          (s * PAD_THICKNESS / 2, 0.0, tz - self.pad_length / 2), "gripper_pad"))
        left, right = self.finger_joints
        joint = Joint(left if s > 0 else right, "prismatic", (0.0, 0.0, self.palm[2]),
                      axis=(s, 0.0, 0.0), limits=(0.0, self.stroke), speed=self.finger_speed,
                      effort=self.grip_force, mimic=None if s > 0 else left)
        return Link(self.finger_links[0 if s > 0 else 1], joint, self.finger_mass, geoms)

    def tree(self, origin: Vec3 = (0.0, 0.0, 0.0), rotation: Rotation = IDENTITY) -> Link:
        """The gripper: the palm on a fixed joint at ``origin`` [m] / ``rotation`` in the
        tip link's frame, the two fingers, and the ``tcp`` link."""
        px, py, pz = self.palm
        width = max(px, self.max_aperture + 2 * (PAD_THICKNESS + self.finger[0]) + 0.01)
        tcp = Link("tcp", Joint("tcp_joint", "fixed", (0.0, 0.0, self.tcp_height)), 0.0)
        return Link(self.root_link, Joint(self.mount_joint, "fixed", origin, rotation),
                    self.palm_mass, (Geom.box((width, py, pz), (0.0, 0.0, pz / 2),
                                              "gripper_body"),),
                    (self._finger("left"), self._finger("right"), tcp))
