"""``ega new embodiment``: write an out-of-tree embodiment package from an arm-only URDF.

:func:`new_embodiment` reads the arm (:func:`ega.robot.urdf_arm.read_arm`), puts a generic
:class:`~ega.robot.parallel_gripper.ParallelGripper` on its flange, copies the collision meshes
into the package, writes the derived URDF, finds the link pairs that touch by design (or takes
an SRDF's), chooses a home (:func:`ega.robot.home.choose_home`) and checks that the workspace
and the drop point are reachable from it; then fills the templates of ``templates/`` (a
pyproject with the ``ega`` entry point, the plugin module, its tests, a README). The package is
written to a temporary directory beside the target and renamed into place at the end, so a
failure leaves nothing behind.
"""

from __future__ import annotations

import keyword
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from string import Template
from typing import Any

import numpy as np

from ega._version import __version__
from ega.errors import InputError
from ega.robot.filtered_kinematics import FilteredKinematics, srdf_disabled_pairs, touching_pairs
from ega.robot.home import HOME_HEIGHT, choose_home, unreachable
from ega.robot.parallel_gripper import ParallelGripper
from ega.robot.urdf_arm import ArmChain, derive_urdf, mesh_filenames, read_arm, resolve_mesh

NAME_PATTERN = re.compile(r"[a-z][a-z0-9_]*")
WORKSPACE = ((0.30, -0.20, 0.0), (0.55, 0.20, 0.20))
"""The default object workspace [m] (that of the built-in embodiments)."""
Box = tuple[tuple[float, float, float], tuple[float, float, float]]
DROP_POINT = (0.10, 0.45, 0.25)
DROP_ZONE = ((-0.05, 0.30, -0.01), (0.25, 0.60, 0.15))
"""The default drop point (the TCP where objects are released [m]) and the drop zone (the box
they must end in [m]), as for the built-in embodiments; :func:`choose_drop` looks further when
the arm cannot reach it."""
DROP_HALF = 0.10
"""Half the side of a chosen drop zone [m]."""
DROP_HEIGHTS = (0.25, 0.20)
"""Heights of a chosen drop point above the floor [m], tried in order (a small arm reaches
the lower one only)."""


def choose_drop(kin: Any, home: Any, workspace: Box
                ) -> tuple[tuple[float, float, float], Box] | None:
    """The first drop point in reach from ``home`` (a top-down pose and its approach): the
    default, else beside the workspace (to its +y, its −y side, then behind it), each with the
    drop zone a square of side 2 · DROP_HALF under it, clear of the workspace; None if none."""
    from ega.robot.home import unreachable

    (x0, y0, _), (x1, y1, _) = workspace
    cx = (x0 + x1) / 2
    gap = DROP_HALF + 0.05
    candidates = [DROP_POINT[:2], (cx, y1 + gap), (cx, y0 - gap), (x0 - gap, (y0 + y1) / 2)]
    for k, (x, y) in enumerate(candidates):
        for z in ((DROP_POINT[2],) if k == 0 else DROP_HEIGHTS):
            point = (round(x, 3), round(y, 3), z)
            if unreachable(kin, home, [point]):
                continue
            if k == 0:
                return DROP_POINT, DROP_ZONE
            zone = ((round(x - DROP_HALF, 3), round(y - DROP_HALF, 3), -0.01),
                    (round(x + DROP_HALF, 3), round(y + DROP_HALF, 3), 0.15))
            return point, zone
    return None
STIFFNESS_ERROR = 0.05
"""Servo error at which a joint's effort limit is reached [rad]: kp = effort / this."""
DEFAULT_EFFORT = 100.0
"""Effort limit where the URDF gives none [N·m]."""
DEFAULT_SPEED = 1.0
"""Joint speed where the URDF gives none [rad/s]."""


@dataclass(frozen=True)
class NewEmbodiment:
    """What :func:`new_embodiment` wrote: the package ``path``, the arm ``chain``, the
    ``home`` [rad], the link pairs left out of the self-collision checks and where they came
    from, and ``warnings`` (unreachable points)."""

    path: Path
    chain: ArmChain
    home: tuple[float, ...]
    disabled: tuple[tuple[str, str], ...]
    disabled_source: str
    warnings: tuple[str, ...] = field(default_factory=tuple)


def check_name(name: str) -> str:
    """``name`` if it can be an embodiment name and a Python module suffix."""
    if not NAME_PATTERN.fullmatch(name) or keyword.iskeyword(name):
        raise InputError("NAME", "name", f"{name!r}: expected a lower-case Python identifier "
                         "(letters, digits, _; a letter first), e.g. ur5 or my_arm")
    return name


def _tuple(values: object, digits: int = 6) -> str:
    """A Python literal for nested tuples of floats, rounded."""
    if isinstance(values, (list, tuple, np.ndarray)):
        inner = ", ".join(_tuple(v, digits) for v in values)
        return f"({inner},)" if len(values) == 1 else f"({inner})"
    if isinstance(values, str):
        return repr(values)
    return repr(round(float(values), digits) + 0.0)  # type: ignore[arg-type]


def _copy_meshes(urdf: Path, module: str, meshes_dir: Path, package_dirs: list[Path]
                 ) -> dict[str, str]:
    """Copy each collision mesh into ``meshes_dir``; filename -> its ``package://`` URI."""
    search = [*package_dirs, *urdf.resolve().parents]
    out: dict[str, str] = {}
    used: set[str] = set()
    for name in mesh_filenames(urdf):
        src = resolve_mesh(name, urdf, search)
        stem, n = src.name, 1
        while stem in used:
            stem, n = f"{src.stem}_{n}{src.suffix}", n + 1
        used.add(stem)
        meshes_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, meshes_dir / stem)
        out[name] = f"package://{module}/model/meshes/{stem}"
    return out


def new_embodiment(name: str, urdf: str | Path, out: str | Path = ".", *,
                   tip_link: str | None = None, base_link: str | None = None,
                   stroke: float = 0.08, grip_force: float = 40.0,
                   srdf: str | Path | None = None,
                   package_dirs: tuple[str | Path, ...] = (),
                   workspace: tuple[tuple[float, float, float], tuple[float, float, float]]
                   = WORKSPACE) -> NewEmbodiment:
    """Write the package ``ega-NAME`` into ``out`` for the arm of ``urdf`` with a generic
    parallel gripper opening ``stroke`` [m] with ``grip_force`` [N] per finger, objects in
    the ``workspace`` box ((x, y, z) min, max [m], in the arm's base frame) (module
    docstring)."""
    check_name(name)
    urdf = Path(urdf)
    dist = name.replace("_", "-")
    module = f"ega_{name}"
    target = Path(out) / f"ega-{dist}"
    if target.exists():
        raise InputError(str(target), "--out", "already exists; remove it or choose another "
                         "--out or NAME")
    if not 0.01 <= stroke <= 0.3:
        raise InputError("--stroke", "stroke", f"{stroke:g} m: expected 0.01 … 0.3 m (the "
                         "widest opening between the pads)")
    chain = read_arm(urdf, tip_link, base_link)
    gripper = ParallelGripper(max_aperture=stroke, grip_force=grip_force)
    Path(out).mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".ega-{dist}-", dir=out))
    try:
        result = _write(stage, name, dist, module, urdf, chain, gripper, srdf,
                        [Path(p) for p in package_dirs], workspace)
        stage.rename(target)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return NewEmbodiment(target, *result)


def _write(stage: Path, name: str, dist: str, module: str, urdf: Path, chain: ArmChain,
           gripper: ParallelGripper, srdf: str | Path | None, package_dirs: list[Path],
           workspace: tuple[tuple[float, float, float], tuple[float, float, float]]
           ) -> tuple[ArmChain, tuple[float, ...], tuple[tuple[str, str], ...], str,
                      tuple[str, ...]]:
    pkg = stage / module
    model = pkg / "model"
    meshes = _copy_meshes(urdf, module, model / "meshes", package_dirs)
    header = (f"Derived by ega new embodiment (ega {__version__}) from {urdf.name}: the arm "
              f"{chain.base} … {chain.tip}, a generic parallel gripper on {chain.tip}, the tcp.")
    model.mkdir(parents=True, exist_ok=True)
    derived = model / f"{name}.urdf"
    derived.write_text(derive_urdf(urdf, chain, gripper.tree(), meshes, header))
    joints = tuple(j.name for j in chain.joints)
    locked = {j: 0.0 for j in gripper.finger_joints}
    kin = _kinematics(urdf, derived, joints, [stage], locked, ())
    if srdf is not None:
        disabled = tuple(srdf_disabled_pairs(srdf))
        source = f"the SRDF {Path(srdf).name}"
    else:
        disabled = tuple(touching_pairs(kin, np.random.default_rng(0)))
        source = "found by ega new: in collision at the zero pose or within 3 cm in 100 " \
                 "random ones"
    kin = _kinematics(urdf, derived, joints, [stage], locked, disabled)
    below = [j.name for j in chain.joints[2:]]
    checked = [link for link in chain.links if link in _children(urdf, below)] + ["tcp"]
    home = choose_home(kin, workspace, checked)
    lo, hi = np.asarray(workspace)
    corners = [(x, y, lo[2] + 0.05) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
    warnings = [f"a top-down grasp at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m is out of reach "
                "from home: choose another --workspace (or edit WORKSPACE)"
                for p in unreachable(kin, home, corners)]
    drop = choose_drop(kin, home, workspace)
    if drop is None:
        drop = DROP_POINT, DROP_ZONE
        warnings.append(f"no drop point beside the workspace is in reach from home (the "
                        f"default {DROP_POINT} m neither): edit DROP_POINT and DROP_ZONE")
    values = _values(name, dist, module, urdf, chain, gripper, home, disabled, source,
                     workspace, drop)
    (stage / "tests").mkdir()
    for template, dest in (("pyproject.toml", stage / "pyproject.toml"),
                           ("plugin.py", pkg / "__init__.py"),
                           ("test_plugin.py", stage / "tests" / "test_plugin.py"),
                           ("README.md", stage / "README.md")):
        text = files("ega.robot").joinpath("templates", f"{template}.tmpl").read_text()
        dest.write_text(Template(text).substitute(values))
    return chain, tuple(float(v) for v in home), disabled, source, tuple(warnings)


def _kinematics(urdf: Path, derived: Path, joints: tuple[str, ...], package_dirs: list[Path],
                locked: dict[str, float], disabled: tuple[tuple[str, str], ...]
                ) -> FilteredKinematics:
    try:
        kin = FilteredKinematics(derived, arm_joints=joints, package_dirs=package_dirs,
                                 locked=locked, disabled_pairs=disabled)
        kin.collision_model  # noqa: B018 (load the meshes now: a bad one is the URDF's fault)
    except ValueError as exc:
        raise InputError(str(urdf), "model", f"Pinocchio cannot build the arm: {exc}") from None
    return kin


def _children(urdf: Path, joints: list[str]) -> set[str]:
    """The child links of the named joints."""
    import xml.etree.ElementTree as ET

    root = ET.parse(urdf).getroot()
    return {j.find("child").get("link", "") for j in root.findall("joint")  # type: ignore[union-attr]
            if j.get("name") in joints and j.find("child") is not None}


def _values(name: str, dist: str, module: str, urdf: Path, chain: ArmChain,
            gripper: ParallelGripper, home: np.ndarray, disabled: tuple[tuple[str, str], ...],
            source: str,
            workspace: tuple[tuple[float, float, float], tuple[float, float, float]],
            drop: tuple[tuple[float, float, float], Box]) -> dict[str, str]:
    efforts = [j.effort if j.effort > 0 else DEFAULT_EFFORT for j in chain.joints]
    speeds = [j.speed if j.speed > 0 else DEFAULT_SPEED for j in chain.joints]
    kp = [round(e / STIFFNESS_ERROR, 1) for e in efforts]
    n = len(chain.joints)
    summary = (f"{chain.name} ({n} DOF, from {urdf.name}) + a generic parallel gripper "
               f"({gripper.max_aperture * 1e3:.0f} mm); EGA 1–4")
    return {
        "name": name, "dist_name": dist, "module": module, "summary": summary,
        "ega_version": __version__, "urdf_source": urdf.name, "urdf_name": urdf.name,
        "base_link": chain.base, "tip_link": chain.tip, "dof": str(n),
        "joint_list": ", ".join(f"`{j.name}`" for j in chain.joints),
        "arm_joints": _tuple([j.name for j in chain.joints]),
        "joint_limits": _tuple([(j.lower, j.upper) for j in chain.joints]),
        "joint_speeds": _tuple(speeds), "joint_efforts": _tuple(efforts),
        "speed_note": "" if all(j.speed > 0 for j in chain.joints)
        else f"; {DEFAULT_SPEED:g} where it gives none",
        "effort_note": "" if all(j.effort > 0 for j in chain.joints)
        else f"; {DEFAULT_EFFORT:g} where it gives none",
        "kp": _tuple(kp), "kv": _tuple([round(k / 10, 1) for k in kp]),
        "max_aperture": repr(gripper.max_aperture), "grip_force": repr(gripper.grip_force),
        "aperture_mm": f"{gripper.max_aperture * 1e3:.0f}",
        "home": _tuple(home, 4), "home_height": f"{HOME_HEIGHT:.2f}",
        "workspace": _tuple(workspace), "drop_point": _tuple(drop[0]),
        "drop_zone": _tuple(drop[1]), "disabled": _tuple(disabled) if disabled else "()",
        "disabled_source": source, "n_disabled": str(len(disabled)),
        "ws_x": f"{workspace[0][0]:.2f}–{workspace[1][0]:.2f}",
        "ws_y": f"{workspace[0][1]:.2f}–{workspace[1][1]:.2f}",
    }
