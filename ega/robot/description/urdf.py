"""The link tree as URDF text (:func:`urdf_text`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ega.robot.description.output import NumberFormat
from ega.robot.description.tree import Geom, Link

CYLINDER_RPY = {"x": "0 1.5707963267949 0", "y": "1.5707963267949 0 0", "z": "0 0 0"}
"""URDF cylinders lie along z: the origin rotation that turns one onto the link's axis."""


def rpy(R: ArrayLike) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of ``R`` = Rz(yaw)·Ry(pitch)·Rx(roll) [rad]."""
    R = np.asarray(R, float)
    pitch = float(np.arcsin(-np.clip(R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) < 1 - 1e-9:
        return float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0]))
    return float(np.arctan2(-R[1, 2], R[1, 1])), pitch, 0.0


def _shape(g: Geom, f: NumberFormat) -> str:
    if g.kind == "box":
        return f'<box size="{f.vec(g.size)}"/>'
    if g.kind == "sphere":
        return f'<sphere radius="{f.num(g.size[0])}"/>'
    return f'<cylinder radius="{f.num(g.size[0])}" length="{f.num(g.size[1])}"/>'


def _link(link: Link, f: NumberFormat) -> list[str]:
    out = [f'  <link name="{link.name}">']
    if link.mass > 0:
        com, inertia = link.inertial()
        out += ["    <inertial>", f'      <origin xyz="{f.vec(com)}" rpy="0 0 0"/>',
                f'      <mass value="{f.num(link.mass)}"/>',
                f'      <inertia ixx="{f.num(inertia[0, 0])}" ixy="{f.num(inertia[0, 1])}" '
                f'ixz="{f.num(inertia[0, 2])}" iyy="{f.num(inertia[1, 1])}" '
                f'iyz="{f.num(inertia[1, 2])}" izz="{f.num(inertia[2, 2])}"/>',
                "    </inertial>"]
    for g in link.geoms:
        origin = f'<origin xyz="{f.vec(g.pos)}" rpy="{CYLINDER_RPY[g.axis]}"/>'
        shape = _shape(g, f)
        out += [f'    <visual>{origin}<geometry>{shape}</geometry>'
                f'<material name="{g.material}"/></visual>',
                f"    <collision>{origin}<geometry>{shape}</geometry></collision>"]
    out.append("  </link>")
    for s in link.sites:  # sites become massless fixed links
        out += [f'  <link name="{s.name}"/>',
                f'  <joint name="{s.name}_joint" type="fixed">',
                f'    <parent link="{link.name}"/>', f'    <child link="{s.name}"/>',
                f'    <origin xyz="{f.vec(s.pos)}" rpy="{f.vec(rpy(s.rotation))}"/>', "  </joint>"]
    return out


def _joint(parent: Link, child: Link, f: NumberFormat) -> list[str]:
    j = child.joint
    assert j is not None  # only the root has no joint
    out = [f'  <joint name="{j.name}" type="{j.kind}">',
           f'    <parent link="{parent.name}"/>', f'    <child link="{child.name}"/>',
           f'    <origin xyz="{f.vec(j.origin)}" rpy="{f.vec(rpy(j.rotation))}"/>']
    if j.kind != "fixed":
        out += [f'    <axis xyz="{f.vec(j.axis)}"/>',
                f'    <limit lower="{f.num(j.limits[0])}" upper="{f.num(j.limits[1])}" '
                f'effort="{f.num(j.effort)}" velocity="{f.num(j.speed)}"/>']
    if j.mimic:
        out.append(f'    <mimic joint="{j.mimic}" multiplier="1" offset="0"/>')
    out.append("  </joint>")
    return out


def urdf_text(root: Link, *, name: str, materials: Mapping[str, Sequence[float]],
              header: str = "", digits: int = 6) -> str:
    """The URDF of the tree at ``root``: robot ``name``, a ``<!-- header -->`` comment, the
    ``materials`` (name -> rgba 0..1) and each link then the joints to its children, depth
    first; numbers with ``digits`` significant digits."""
    f = NumberFormat(digits)
    lines = ['<?xml version="1.0"?>']
    if header:
        lines.append(f"<!-- {header} -->")
    lines.append(f'<robot name="{name}">')
    lines += [f'  <material name="{n}"><color rgba="{f.vec(c)}"/></material>'
              for n, c in materials.items()]

    def visit(link: Link) -> None:
        lines.extend(_link(link, f))
        for c in link.children:
            lines.extend(_joint(link, c, f))
            visit(c)

    visit(root)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
