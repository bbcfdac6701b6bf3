"""A URDF's visual geometry for the viewer, read without Pinocchio's mesh loader.

Every ``<visual>`` of every link becomes a :class:`VisualGeom` (box, cylinder, sphere, capsule
or a trimesh-loaded mesh, at its ``<origin>`` in the link frame, in its material's colour).
Mesh files are found like Pinocchio finds them (``package://PKG/…`` under ``package_dirs``,
then ``ROS_PACKAGE_PATH``; ``file://``; absolute; relative to the URDF's folder) and read with
trimesh (COLLADA through pycollada). A visual whose mesh cannot be read (missing file, unknown
or malformed format) is replaced by its link's collision geometry — or left out when that
cannot be read either — and a one-line warning names the URDF and the mesh.
"""

from __future__ import annotations

import logging
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.errors import InputError

log = logging.getLogger(__name__)

DEFAULT_RGBA = (0.8, 0.8, 0.8, 1.0)
"""A visual with no material and a mesh with no colour of its own [0, 1]."""

KINDS = ("box", "cylinder", "sphere", "capsule", "mesh")


@dataclass(frozen=True)
class VisualGeom:
    """One drawable piece of a link.

    ``size``: box full edge lengths, or (radius, length) of a cylinder / capsule, or (radius,)
    of a sphere [m]; ``vertices`` (V, 3) [m, scaled] and ``faces`` (F, 3) of a mesh.
    """

    name: str
    link: str
    origin: NDArray[np.float64]
    kind: str
    rgba: tuple[float, float, float, float]
    size: tuple[float, ...] = ()
    vertices: NDArray[np.float64] | None = None
    faces: NDArray[np.int64] | None = None
    fallback: bool = False  # the link's collision geometry, drawn for an unreadable mesh


def _floats(text: str | None, n: int, default: float) -> NDArray[np.float64]:
    values = [float(v) for v in (text or "").split()]
    return np.array(values if len(values) == n else [default] * n, float)


def origin_matrix(element: ET.Element | None) -> NDArray[np.float64]:
    """(4, 4) pose of an ``<origin xyz rpy>`` element (URDF fixed-axis roll-pitch-yaw) [m]."""
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    if element is not None:
        T[:3, :3] = Rotation.from_euler("xyz", _floats(element.get("rpy"), 3, 0.0)).as_matrix()
        T[:3, 3] = _floats(element.get("xyz"), 3, 0.0)
    return T


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: Sequence[str | Path]) -> Path:
    """The file a URDF mesh ``filename`` names (may not exist: the first candidate then)."""
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        roots = [*map(str, package_dirs),
                 *filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep))]
        candidates = [Path(root) / rest for root in roots]
        for c in candidates:
            if c.is_file():
                return c
        return candidates[0] if candidates else Path(rest)
    if filename.startswith("file://"):
        return Path(filename[len("file://"):])
    path = Path(filename)
    return path if path.is_absolute() else urdf_dir / path


class MeshError(Exception):
    """A mesh file that cannot be drawn (the message says why, on one line)."""


def load_mesh(path: Path) -> tuple[NDArray[np.float64], NDArray[np.int64], tuple[float, ...]]:
    """Vertices, faces and main colour (RGBA in [0, 1], or ``()``) of a mesh file, through
    trimesh (any of its formats; COLLADA needs pycollada)."""
    if not path.is_file():
        raise MeshError("no such file")
    import trimesh

    try:
        mesh: Any = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # a reader's failure, whatever its kind, is the file's problem
        first = (str(exc).strip().splitlines() or [""])[0]
        kind = type(exc).__name__
        raise MeshError((first if first.startswith(kind) else f"{kind}: {first}")[:160]) \
            from None
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), np.int64).reshape(-1, 3)
    if len(faces) == 0:
        raise MeshError("no triangles in it")
    color: tuple[float, ...] = ()
    try:
        visual = mesh.visual
        if visual.kind == "texture":  # COLLADA materials: their main colour
            color = tuple(float(c) / 255.0 for c in visual.material.main_color[:4])
        elif visual.kind is not None:  # None: the file has no colours
            color = tuple(float(c) / 255.0 for c in visual.main_color[:4])
    except Exception:  # visuals trimesh cannot summarise: the default colour
        color = ()
    mesh.merge_vertices(merge_tex=True, merge_norm=True)  # one vertex per corner: 5x smaller
    return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), color


def _materials(root: ET.Element) -> dict[str, tuple[float, float, float, float]]:
    out = {}
    for m in root.findall("material"):
        color = m.find("color")
        if m.get("name") and color is not None:
            rgba = _floats(color.get("rgba"), 4, 1.0)
            out[str(m.get("name"))] = (float(rgba[0]), float(rgba[1]), float(rgba[2]),
                                       float(rgba[3]))
    return out


def _rgba(visual: ET.Element, named: dict[str, tuple[float, float, float, float]]
          ) -> tuple[float, float, float, float] | None:
    material = visual.find("material")
    if material is None:
        return None
    color = material.find("color")
    if color is not None:
        c = _floats(color.get("rgba"), 4, 1.0)
        return float(c[0]), float(c[1]), float(c[2]), float(c[3])
    return named.get(str(material.get("name")))


class _Reader:
    def __init__(self, urdf: Path, package_dirs: Sequence[str | Path]) -> None:
        self.urdf = urdf
        self.package_dirs = package_dirs
        self.cache: dict[Path, tuple[NDArray[np.float64], NDArray[np.int64],
                                     tuple[float, ...]]] = {}

    def geometry(self, element: ET.Element) -> dict[str, Any]:
        """Keyword arguments of a :class:`VisualGeom` for a ``<visual>`` / ``<collision>``
        (raises :class:`MeshError` for an unreadable mesh, ``ValueError`` for no geometry)."""
        geom = element.find("geometry")
        shape = next((g for g in (geom if geom is not None else []) if g.tag in KINDS), None)
        if shape is None:
            raise ValueError("no geometry")
        if shape.tag == "box":
            return {"kind": "box", "size": tuple(map(float, _floats(shape.get("size"), 3, 0.0)))}
        if shape.tag == "sphere":
            return {"kind": "sphere", "size": (float(shape.get("radius", 0.0)),)}
        if shape.tag in ("cylinder", "capsule"):
            return {"kind": shape.tag, "size": (float(shape.get("radius", 0.0)),
                                                float(shape.get("length", 0.0)))}
        filename = str(shape.get("filename", ""))
        path = resolve_mesh(filename, self.urdf.parent, self.package_dirs).resolve()
        if path not in self.cache:
            self.cache[path] = load_mesh(path)
        v, f, color = self.cache[path]
        scale = _floats(shape.get("scale"), 3, 1.0)
        return {"kind": "mesh", "vertices": v * scale, "faces": f, "mesh_rgba": color}


def read_visuals(urdf_path: str | Path, package_dirs: Sequence[str | Path] = ()
                 ) -> list[VisualGeom]:
    """Every link's visual geometry (named ``<link>_<k>``), in document order; see the
    module docstring for unreadable meshes."""
    urdf = Path(urdf_path)
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InputError(str(urdf), "urdf", f"readable URDF XML ({exc})") from None
    named = _materials(root)
    reader = _Reader(urdf, package_dirs)
    out: list[VisualGeom] = []
    for link in root.findall("link"):
        link_name = str(link.get("name"))
        k = 0
        fell_back = False
        for visual in link.findall("visual"):
            rgba = _rgba(visual, named)
            try:
                pieces = [(visual, reader.geometry(visual), False)]
            except ValueError:
                continue
            except MeshError as exc:
                mesh = visual.find("geometry/mesh")
                filename = "?" if mesh is None else mesh.get("filename", "?")
                pieces = [] if fell_back else _collision_pieces(link, reader)
                instead = "its link's collision geometry" if pieces else "nothing"
                if fell_back:
                    instead = "nothing more (the collision geometry is already drawn)"
                log.warning("%s: cannot load the visual mesh %s of link %s (%s): drawing %s "
                            "instead", urdf, filename, link_name, exc, instead)
                fell_back = fell_back or bool(pieces)
            for element, kw, fallback in pieces:
                mesh_rgba = kw.pop("mesh_rgba", ())
                color = rgba or (tuple(mesh_rgba) if len(mesh_rgba) == 4 else DEFAULT_RGBA)
                out.append(VisualGeom(name=f"{link_name}_{k}", link=link_name,
                                      origin=origin_matrix(element.find("origin")),
                                      rgba=color,  # type: ignore[arg-type]
                                      fallback=fallback, **kw))
                k += 1
    return out


def _collision_pieces(link: ET.Element, reader: _Reader
                      ) -> list[tuple[ET.Element, dict[str, Any], bool]]:
    pieces = []
    for collision in link.findall("collision"):
        try:
            pieces.append((collision, reader.geometry(collision), True))
        except (ValueError, MeshError):
            continue
    return pieces
