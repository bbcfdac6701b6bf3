"""The link tree as MJCF: the bodies (:func:`mjcf_bodies`) and a whole robot file
(:func:`mjcf_text`), styled by the robot through :class:`MjcfStyle`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ega.robot.description.output import AttrValue, NumberFormat
from ega.robot.description.tree import Geom, Joint, Link, Rotation, Vec3

AXIS_VECTORS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
NO_OPTION_NOTE = (
    "<!-- No <option>: the world sets it (recommended: timestep 0.002, integrator implicitfast,",
    "     cone elliptic, impratio 10; see README.md). -->",
)
"""The comment a robot file carries where a world file would have its ``<option>``."""


def quat(R: ArrayLike) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of the rotation matrix ``R`` (Shepperd's method: the
    largest of 1 + trace and the diagonal picks the stable formula)."""
    R = np.asarray(R, float)
    t = np.trace(R)
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = (s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = ((R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s)
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = ((R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s)
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = ((R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4)
    qa = np.asarray(q) / np.linalg.norm(q)
    return tuple(float(v) for v in qa)  # type: ignore[return-value]


def position_servos(joints: Sequence[str], kp: Sequence[float], kv: Sequence[float],
                    limits: Sequence[tuple[float, float]], efforts: Sequence[float],
                    digits: int = 6) -> list[str]:
    """A ``<position>`` actuator per joint, named as its joint: gains ``kp`` [N·m/rad] and
    ``kv`` [N·m·s/rad], ``ctrlrange`` the joint's ``limits`` [rad], ``forcerange``
    ±``efforts`` [N·m]."""
    f = NumberFormat(digits)
    out = []
    for n, p, d, lim, e in zip(joints, kp, kv, limits, efforts, strict=True):
        attrs = f.attrs(dict(name=n, joint=n, kp=p, kv=d, ctrlrange=lim, forcerange=(-e, e)))
        out.append(f"<position{attrs}/>")
    return out


def joint_attributes(j: Joint) -> dict[str, AttrValue]:
    """A moving joint's own attributes after its name: ``type="slide"`` for a prismatic one,
    ``axis``, ``range``."""
    out: dict[str, AttrValue] = {"type": "slide"} if j.kind == "prismatic" else {}
    out.update(axis=j.axis, range=j.limits)
    return out


@dataclass(frozen=True)
class MjcfStyle:
    """The robot's side of its MJCF bodies, as plain data.

    Attributes:
        material_prefix: geoms get ``material="<prefix><geom.material>"``.
        childclass: the root body's ``childclass`` (the robot's default class), or None.
        digits: significant digits of the numbers.
        gravcomp: every body ``gravcomp="1"`` (gravity compensated, as by a robot controller).
        geom_classes: geom material -> the geom's default class.
        joint_attrs: joint name -> attributes added to :func:`joint_attributes` (a ``class``
            comes first, a key already there is replaced in place, None leaves it out: e.g.
            ``{"class": "jaw", "type": None}`` for a slide whose class sets the type;
            ``{"armature": 0.1, "damping": 2.0}`` [kg·m², N·m·s/rad]).
        site_attrs: every site's attributes after its position (size [m], rgba, ...).
        extras: link name -> element lines written into its body after its geoms and sites
            (sites of the MJCF only, cameras, ...).
    """

    material_prefix: str = ""
    childclass: str | None = None
    digits: int = 6
    gravcomp: bool = True
    geom_classes: Mapping[str, str] = field(default_factory=dict)
    joint_attrs: Mapping[str, Mapping[str, AttrValue | None]] = field(default_factory=dict)
    site_attrs: Mapping[str, AttrValue] = field(default_factory=lambda: {"size": 0.004})
    extras: Mapping[str, Sequence[str]] = field(default_factory=dict)

    def joint(self, j: Joint) -> dict[str, AttrValue]:
        """The attributes of joint ``j`` after its name."""
        extra = dict(self.joint_attrs.get(j.name, {}))
        out: dict[str, AttrValue | None] = {}
        if "class" in extra:
            out["class"] = extra.pop("class")
        out.update(joint_attributes(j))
        out.update(extra)
        return {k: v for k, v in out.items() if v is not None}


def _is_identity(R: Rotation) -> bool:
    return bool(np.allclose(np.asarray(R, float), np.eye(3)))


def _geom(g: Geom, style: MjcfStyle, f: NumberFormat) -> str:
    if g.kind == "box":
        shape = f'type="box" size="{f.vec(np.asarray(g.size) / 2)}"'
    elif g.kind == "sphere":
        shape = f'type="sphere" size="{f.num(g.size[0])}"'
    else:
        shape = f'type="cylinder" size="{f.num(g.size[0])} {f.num(g.size[1] / 2)}"'
        if g.axis != "z":
            shape += f' zaxis="{f.vec(AXIS_VECTORS[g.axis])}"'
    cls = style.geom_classes.get(g.material)
    klass = f' class="{cls}"' if cls else ""
    return f'<geom{klass} {shape} pos="{f.vec(g.pos)}" material="{style.material_prefix}' \
           f'{g.material}"/>'


def _site(name: str, pos: Vec3, rotation: Rotation, style: MjcfStyle, f: NumberFormat) -> str:
    q = "" if _is_identity(rotation) else f' quat="{f.vec(quat(rotation))}"'
    return f'<site name="{name}" pos="{f.vec(pos)}"{q}{f.attrs(style.site_attrs)}/>'


def _body(link: Link, depth: int, style: MjcfStyle, f: NumberFormat) -> list[str]:
    ind, inner = "  " * depth, "  " * (depth + 1)
    j = link.joint
    if j is None:
        attrs = f' childclass="{style.childclass}"' if style.childclass else ""
    else:
        attrs = f' pos="{f.vec(j.origin)}"'
        if not _is_identity(j.rotation):
            attrs += f' quat="{f.vec(quat(j.rotation))}"'
    if style.gravcomp:
        attrs += ' gravcomp="1"'
    out = [f'{ind}<body name="{link.name}"{attrs}>']
    if link.mass > 0:
        com, inertia = link.inertial()
        full = f.vec(inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]])
        out.append(f'{inner}<inertial pos="{f.vec(com)}" mass="{f.num(link.mass)}" '
                   f'fullinertia="{full}"/>')
    if j is not None and j.kind != "fixed":
        out.append(f'{inner}<joint name="{j.name}"{f.attrs(style.joint(j))}/>')
    out += [inner + _geom(g, style, f) for g in link.geoms]
    out += [inner + _site(s.name, s.pos, s.rotation, style, f) for s in link.sites]
    out += [inner + e for e in style.extras.get(link.name, ())]
    for c in link.children:
        if c.is_frame():
            assert c.joint is not None
            out.append(inner + _site(c.name, c.joint.origin, c.joint.rotation, style, f))
        else:
            out.extend(_body(c, depth + 1, style, f))
    out.append(f"{ind}</body>")
    return out


def mjcf_bodies(root: Link, style: MjcfStyle, depth: int = 2) -> list[str]:
    """The tree as nested ``<body>`` lines, indented two spaces a level from ``depth``."""
    return _body(root, depth, style, NumberFormat(style.digits))


def _block(tag: str, lines: Sequence[str]) -> list[str]:
    return ["", f"  <{tag}>", *(f"    {s}" if s else "" for s in lines), f"  </{tag}>"]


def mjcf_text(root: Link, *, model: str, style: MjcfStyle,
              materials: Mapping[str, Sequence[float]], header: str = "",
              defaults: Sequence[str] = (), sections: Mapping[str, Sequence[str]] | None = None,
              note: Sequence[str] = NO_OPTION_NOTE) -> str:
    """A robot's MJCF file: ``<!-- header -->``, ``<mujoco model=...>`` with the compiler
    (radians, autolimits), the ``note`` comment, ``<default>`` holding the ``defaults`` lines,
    the ``materials`` (name -> rgba 0..1, names prefixed by ``style.material_prefix``), the
    worldbody with the tree, then one block per ``sections`` item (tag -> lines, e.g.
    ``"actuator"``, ``"sensor"``, ``"contact"``) in order. Block lines are given without
    their indentation (each is indented four spaces)."""
    f = NumberFormat(style.digits)
    out = [f"<!-- {header} -->"] if header else []
    out += [f'<mujoco model="{model}">', '  <compiler angle="radian" autolimits="true"/>']
    out += [f"  {s}" for s in note]
    if defaults:
        out += _block("default", defaults)
    out += _block("asset", [f'<material name="{style.material_prefix}{n}" rgba="{f.vec(c)}"/>'
                            for n, c in materials.items()])
    out += ["", "  <worldbody>", *mjcf_bodies(root, style, 2), "  </worldbody>"]
    for tag, lines in (sections or {}).items():
        out += _block(tag, lines)
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


def _tuned_options() -> dict[str, float | str]:
    return {"timestep": 0.002, "integrator": "implicitfast", "cone": "elliptic",
            "impratio": 10.0}


@dataclass(frozen=True)
class MjcfNames:
    """The names in a robot's MJCF that the core looks up (prefix them with the attach
    prefix); an embodiment subclasses it with its own defaults and extra names.

    Attributes:
        root_body: the body to attach (``frame.attach_body(spec.body(root_body), prefix)``).
        tcp_site: the TCP (equal to the URDF frame of the same name).
        ft_site: the wrist F/T frame; the sensors give the wrench the sensor exerts on the tool
            side (the hand and anything it holds), in this frame.
        force_sensor, torque_sensor: the 3-axis ``force`` [N] and ``torque`` [N·m] sensors.
        arm_actuators: position actuators, one per arm joint, ctrl in [rad].
        tool_bodies: the bodies on the tool side of the F/T sensor, the first its root.
        recommended_options: ``mjOption`` values the model was tuned with (the robot file
            sets none, so that attaching it never conflicts with the world's options).
    """

    root_body: str = "base_link"
    tcp_site: str = "tcp"
    ft_site: str = "ft"
    force_sensor: str = "wrist_force"
    torque_sensor: str = "wrist_torque"
    arm_actuators: tuple[str, ...] = ()
    tool_bodies: tuple[str, ...] = ()
    recommended_options: Mapping[str, float | str] = field(default_factory=_tuned_options)
