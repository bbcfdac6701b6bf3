"""An arm-only URDF read as a kinematic chain, and the derived URDF an embodiment loads.

:func:`read_arm` finds the chain of movable joints from a base link to a tip link (the flange)
and their limits. :func:`derive_urdf` writes the URDF the embodiment's kinematics (Pinocchio)
and simulation (MuJoCo) both load, so that the two agree by construction:

- only the base link's subtree is kept (a root ``world`` link and its joint are dropped: the
  embodiment's ``base_pose`` places the robot);
- ``continuous`` joints become ``revolute`` with ±π limits (Pinocchio gives a continuous joint
  two coordinates; the core wants one per joint);
- Gazebo and transmission elements are dropped; each link's ``<visual>`` is replaced by its
  collision geometry (a viewer then needs no Collada meshes);
- mesh files are renamed by a mapping (the caller copies them beside the URDF);
- a tree (a gripper, :mod:`ega.robot.parallel_gripper`) is grafted on the tip link.

xml.etree only: nothing here imports Pinocchio or MuJoCo.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from ega.errors import InputError
from ega.io.xml_file import read_xml
from ega.robot.description.tree import Link
from ega.robot.description.urdf import urdf_text

MOVABLE = ("revolute", "continuous", "prismatic")
"""URDF joint types that move (``floating`` and ``planar`` are not arm joints)."""
DEFAULT_TIPS = ("tool0", "flange", "ee_link")
"""Tip links looked for, in order, when none is named (ROS-Industrial's ``tool0`` first)."""


@dataclass(frozen=True)
class ArmJoint:
    """One movable joint of the chain: ``kind`` (URDF type), limits [rad or m], speed
    [rad/s or m/s] and effort [N·m or N] (0 where the URDF gives none)."""

    name: str
    kind: str
    lower: float
    upper: float
    speed: float
    effort: float


@dataclass(frozen=True)
class ArmChain:
    """The arm of a URDF: ``base`` (root) and ``tip`` links, the movable ``joints`` from base to
    tip, every ``links`` name of the file, the robot's ``name``."""

    name: str
    base: str
    tip: str
    joints: tuple[ArmJoint, ...]
    links: tuple[str, ...]


def _parse(path: Path) -> ET.Element:
    root = read_xml(path, "urdf")
    if root.tag != "robot":
        raise InputError(str(path), "urdf", f"expected a <robot> root element, got <{root.tag}>")
    return root


def _parents(root: ET.Element) -> dict[str, ET.Element]:
    """child link name -> the joint element leading to it."""
    return {j.find("child").get("link", ""): j for j in root.findall("joint")  # type: ignore[union-attr]
            if j.find("child") is not None}


def _root_link(path: Path, links: list[str], parents: Mapping[str, ET.Element]) -> str:
    roots = [n for n in links if n not in parents]
    if len(roots) != 1:
        raise InputError(str(path), "link", f"expected one root link, found {roots}")
    return roots[0]


def _default_base(root_link: str, root: ET.Element) -> str:
    """The root link, or its only child when the root is a ``world`` link (fixed joint)."""
    if root_link != "world":
        return root_link
    out = [j for j in root.findall("joint") if j.find("parent") is not None
           and j.find("parent").get("link") == "world"]  # type: ignore[union-attr]
    if len(out) == 1 and out[0].get("type") == "fixed":
        return out[0].find("child").get("link", "")  # type: ignore[union-attr]
    return root_link


def _default_tip(path: Path, links: list[str], chain_of: Callable[[str], list[ET.Element]]
                 ) -> str:
    for name in DEFAULT_TIPS:
        if name in links:
            return name
    depth = {n: sum(j.get("type") in MOVABLE for j in chain_of(n)) for n in links}
    deepest = max(depth.values(), default=0)
    ends = [n for n in links if depth[n] == deepest]
    if deepest == 0 or len(ends) != 1:
        raise InputError(str(path), "tip link", f"cannot tell the flange among {ends}; name it "
                         "with --tip-link")
    return ends[0]


def read_arm(path: str | Path, tip_link: str | None = None,
             base_link: str | None = None) -> ArmChain:
    """The arm of the URDF at ``path``: the movable joints from ``base_link`` (default: the
    root link, or its child under a root ``world`` link) to ``tip_link`` (default: ``tool0``,
    ``flange`` or ``ee_link``, else the link at the end of the longest chain)."""
    path = Path(path)
    root = _parse(path)
    links = [e.get("name", "") for e in root.findall("link")]
    parents = _parents(root)

    def chain_of(link: str) -> list[ET.Element]:
        out = []
        while link in parents:
            out.append(parents[link])
            link = parents[link].find("parent").get("link", "")  # type: ignore[union-attr]
        return out[::-1]

    top = _root_link(path, links, parents)
    base = base_link or _default_base(top, root)
    tip = tip_link or _default_tip(path, links, chain_of)
    for field, name in (("base link", base), ("tip link", tip)):
        if name not in links:
            raise InputError(str(path), field, f"no link {name!r}; links: {', '.join(links)}")
    chain = chain_of(tip)
    above = [j.find("parent").get("link") for j in chain]  # type: ignore[union-attr]
    if base != tip and base not in above:
        raise InputError(str(path), "tip link", f"{tip!r} does not lie below the base link "
                         f"{base!r}")
    chain = chain[above.index(base):] if base != tip else []
    joints = tuple(_arm_joint(path, j) for j in chain if j.get("type") in MOVABLE)
    if not joints:
        raise InputError(str(path), "joints", f"no movable joint between {base!r} and {tip!r}")
    return ArmChain(root.get("name", path.stem), base, tip, joints, tuple(links))


def _arm_joint(path: Path, j: ET.Element) -> ArmJoint:
    kind, name = j.get("type", ""), j.get("name", "")
    limit = j.find("limit")

    def get(key: str, default: float) -> float:
        value = limit.get(key) if limit is not None else None
        try:
            return float(value) if value is not None else default
        except ValueError:
            raise InputError(str(path), f"joint {name} limit {key}",
                             f"{value!r}: expected a number") from None
    if kind == "continuous":
        lo, hi = -math.pi, math.pi
    else:
        lo, hi = get("lower", 0.0), get("upper", 0.0)
        if not hi > lo:
            raise InputError(str(path), f"joint {name}", f"limits [{lo}, {hi}]: expected "
                             "lower < upper")
    return ArmJoint(name, kind, lo, hi, get("velocity", 0.0), get("effort", 0.0))


def mesh_filenames(path: str | Path) -> list[str]:
    """Every distinct ``<mesh filename>`` of the URDF's collision geometry, in file order."""
    root = _parse(Path(path))
    out: list[str] = []
    for m in root.iterfind("link/collision/geometry/mesh"):
        name = m.get("filename", "")
        if name not in out:
            out.append(name)
    return out


def resolve_mesh(filename: str, urdf: Path, package_dirs: Iterable[Path]) -> Path:
    """The file a URDF mesh ``filename`` names: ``package://PKG/...`` under one of
    ``package_dirs``, ``file://`` or an absolute path, or a path relative to the URDF."""
    if filename.startswith("package://"):
        rel = filename[len("package://"):]
        for d in package_dirs:
            if (Path(d) / rel).is_file():
                return Path(d) / rel
        raise InputError(str(urdf), "mesh", f"{filename} not found under any package dir "
                         f"({', '.join(map(str, package_dirs)) or 'none given: --package-dir'})")
    p = Path(filename[len("file://"):] if filename.startswith("file://") else filename)
    p = p if p.is_absolute() else urdf.parent / p
    if not p.is_file():
        raise InputError(str(urdf), "mesh", f"{filename}: no such file")
    return p


def derive_urdf(path: str | Path, chain: ArmChain, graft: Link | None = None,
                meshes: Mapping[str, str] | None = None, header: str = "") -> str:
    """The derived URDF text (module docstring) of the arm ``chain`` read from ``path``, with
    ``graft`` (a tree whose root joint is the mount) under ``chain.tip`` and mesh filenames
    renamed by ``meshes``."""
    path = Path(path)
    root = _parse(path)
    keep = _subtree(root, chain.base)
    for e in list(root):
        child = e.find("child")
        above_or_outside = child is None or child.get("link") == chain.base or \
            child.get("link") not in keep
        if e.tag in ("gazebo", "transmission") or \
                (e.tag == "link" and e.get("name", "") not in keep) or \
                (e.tag == "joint" and above_or_outside):
            root.remove(e)
    for j in root.findall("joint"):
        if j.get("type") == "continuous":
            j.set("type", "revolute")
            limit = j.find("limit")
            if limit is None:
                limit = ET.SubElement(j, "limit", {"effort": "0", "velocity": "0"})
            limit.set("lower", repr(-math.pi))
            limit.set("upper", repr(math.pi))
    for link in root.findall("link"):
        for v in link.findall("visual"):
            link.remove(v)
        for c in link.findall("collision"):
            visual = ET.fromstring(ET.tostring(c))
            visual.tag = "visual"
            link.insert(list(link).index(c), visual)
    for m in root.iter("mesh"):
        name = m.get("filename", "")
        if meshes and name in meshes:
            m.set("filename", meshes[name])
    if graft is not None:
        _graft(root, chain, graft)
    ET.indent(root, "  ")
    text = ET.tostring(root, encoding="unicode")
    comment = f"<!-- {header} -->\n" if header else ""
    return f'<?xml version="1.0"?>\n{comment}{text}\n'


def _subtree(root: ET.Element, base: str) -> set[str]:
    children: dict[str, list[str]] = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None:
            children.setdefault(p.get("link", ""), []).append(c.get("link", ""))
    out, todo = set(), [base]
    while todo:
        n = todo.pop()
        out.add(n)
        todo.extend(children.get(n, []))
    return out


def _graft(root: ET.Element, chain: ArmChain, graft: Link) -> None:
    from ega.robot.parallel_gripper import MATERIALS

    clash = sorted({link.name for link in graft.walk()} & set(chain.links))
    if clash:
        raise InputError(chain.name, "links", f"the URDF already has {', '.join(clash)}, which "
                         "the gripper adds; use an arm-only URDF or another --tip-link")
    holder = Link(chain.tip, None, 0.0, (), (graft,))
    extra = ET.fromstring(urdf_text(holder, name="graft", materials=MATERIALS))
    for e in extra:
        if e.tag == "link" and e.get("name") == chain.tip:
            continue
        root.append(e)
