"""A robot as a tree of links with primitive geometry, written out as URDF and MJCF.

One description gives both model files, so the kinematics (Pinocchio, from the URDF) and the
simulation (MuJoCo, from the MJCF) cannot drift apart. numpy only: nothing here imports a
simulator. The data model (:mod:`.tree`), all lengths in metres, angles in radians, masses in
kilograms:

- :class:`Link` — a rigid body: ``name``, the :class:`Joint` from its parent (``None`` at the
  root), ``mass`` [kg], ``geoms`` (its collision/visual primitives), ``children`` (links) and
  ``sites`` (named frames). The inertia is that of the geoms as uniform solids carrying the
  link's mass, shared out by volume. A link's frame is its parent joint's frame (URDF).
- :class:`Joint` — ``kind`` ``"revolute"``, ``"prismatic"`` or ``"fixed"``; ``origin`` [m] and
  ``rotation`` (3×3) of the child frame in the parent frame at q = 0; ``axis`` (a unit vector
  in the child frame); ``limits`` [rad] or [m]; ``speed`` [rad/s] or [m/s]; ``effort`` [N·m]
  or [N]; ``mimic``: the joint this one follows 1:1 (URDF ``<mimic>``).
- :class:`Geom` — ``"box"`` (full extents x, y, z), ``"cylinder"`` (radius, length, along the
  link's ``"x"``, ``"y"`` or ``"z"`` axis) or ``"sphere"`` (radius,) [m], centred at ``pos``
  in the link frame; ``material`` names a colour of the writers' ``materials``.
- :class:`Site` — a named frame on a link (``pos`` [m], ``rotation``): a massless fixed link
  ``<name>`` on the joint ``<name>_joint`` in the URDF, a ``<site>`` in the MJCF. A massless
  leaf link without geoms on a fixed joint (e.g. a TCP kept as a URDF link) is also written as
  a ``<site>`` in the MJCF, at its joint's origin.

Writers: :func:`~.urdf.urdf_text` (the whole URDF), :func:`~.mjcf.mjcf_text` (a whole robot
MJCF: bodies from the tree; defaults, actuators, sensors, tendons, contact exclusions and the
like given by the robot as text lines; :func:`~.mjcf.position_servos` writes an arm's servos)
with an :class:`~.mjcf.MjcfStyle` (default classes, material names, extra joint attributes and
elements per body, as plain data); :func:`~.output.write_or_check` is a generator script's
``main`` (write the files, or ``--check`` that they are up to date). A plugin imports them
from ``ega.api``. A one-joint arm::

    grey = {"grey": (0.5, 0.5, 0.5, 1.0)}
    arm = Link("arm", Joint("shoulder", "revolute", (0.0, 0.0, 0.1), axis=(0.0, 1.0, 0.0),
                            limits=(-1.0, 1.0), speed=2.0, effort=20.0),
               1.5, (Geom.cylinder(0.03, 0.4, (0.0, 0.0, 0.2), material="grey"),))
    base = Link("base", None, 5.0, (Geom.box((0.2, 0.2, 0.1), (0.0, 0.0, 0.05), "grey"),),
                (arm,))
    urdf = urdf_text(base, name="toy", materials=grey)
    mjcf = mjcf_text(base, model="toy", style=MjcfStyle(), materials=grey,
                     sections={"actuator": ['<motor name="shoulder" joint="shoulder"/>']})
"""

from ega.robot.description.mjcf import (
    MjcfStyle,
    joint_attributes,
    mjcf_bodies,
    mjcf_text,
    position_servos,
)
from ega.robot.description.output import AttrValue, NumberFormat, write_or_check
from ega.robot.description.tree import Geom, Joint, Link, Site, as_rotation, frame_poses
from ega.robot.description.urdf import urdf_text

__all__ = ["AttrValue", "Geom", "Joint", "Link", "MjcfStyle", "NumberFormat", "Site",
           "as_rotation", "frame_poses", "joint_attributes", "mjcf_bodies", "mjcf_text",
           "position_servos", "urdf_text", "write_or_check"]
