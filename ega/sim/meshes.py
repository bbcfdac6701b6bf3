"""User meshes (STL or OBJ, metres) as objects: repaired, split into parts, and each concave
part decomposed into convex pieces for the physics (:mod:`ega.sim.decompose`).

Scans come with stray fragments (a few triangles beside the object): a part whose convex
hull has less than :data:`FRAGMENT_FRACTION` of the largest part's volume, or no volume at
all, is dropped with a one-line warning saying how many and how big, as long as a part with a
volume remains. Open or non-manifold scans are repaired where trimesh can
(:mod:`ega.sim.repair`), with a one-line warning. When a part is decomposed into several
pieces, the whole mesh is kept as the object's visual mesh (rendered, seen by the oracle; it
does not collide) and the pieces only collide.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ega.errors import InputError
from ega.sim.decompose import DEFAULT_PARAMS, DecomposeParams, decompose_parts, file_hash
from ega.sim.objects import ObjectDef, Piece
from ega.sim.repair import repair_mesh

MAX_PARTS = 256
FRAGMENT_FRACTION = 0.01
"""A part whose convex-hull volume is below this fraction of the largest part's is a stray
fragment of the scan, not part of the object [-]."""
MIN_VOLUME = 1e-9
"""Convex hulls below this volume are flat or degenerate [m³]."""


@dataclass(frozen=True, eq=False)
class MeshImport:
    """What the simulator makes of a mesh file.

    Attributes:
        obj: the object (collision pieces, and the visual mesh when decomposed).
        parts: connected parts kept.
        dropped: convex-hull volumes of the stray fragments dropped [m³].
        largest_part: convex-hull volume of the largest part [m³].
        repairs: what was repaired (empty: nothing).
        volume: the mesh's volume when watertight, else None [m³].
        decompose_seconds: time the decomposition took [s] (0: cached or not decomposed).
        cached: whether the decomposition came from the cache (None: not decomposed).
    """

    obj: ObjectDef
    parts: int
    dropped: list[float] = field(default_factory=list)
    largest_part: float = 0.0
    repairs: list[str] = field(default_factory=list)
    volume: float | None = None
    decompose_seconds: float = 0.0
    cached: bool | None = None

    def warnings(self, filename: str) -> list[str]:
        """The one-line warnings of this import."""
        out = []
        if self.dropped:
            out.append(f"{filename}: dropped {len(self.dropped)} stray fragment(s) of the mesh, "
                       f"the largest {max(self.dropped) * 1e6:.3g} cm³ (the object's largest part: "
                       f"{self.largest_part * 1e6:.3g} cm³)")
        if self.repairs:
            out.append(f"{filename}: repaired the mesh: {'; '.join(self.repairs)}")
        return out


def mesh_object(path: Path, *, scale: float = 1.0, mass: float = 0.1, friction: float = 0.8,
                color: tuple[float, float, float] = (0.5, 0.5, 0.5), name: str | None = None,
                source: str = "", entry: str = "object",
                decompose: DecomposeParams | None = DEFAULT_PARAMS) -> ObjectDef:
    """An object from a mesh file (see :func:`import_mesh`), warning once per fragment drop
    or repair."""
    result = import_mesh(path, scale=scale, mass=mass, friction=friction, color=color,
                         name=name, source=source, entry=entry, decompose=decompose)
    for line in result.warnings(path.name):
        warnings.warn(line, UserWarning, stacklevel=2)
    return result.obj


def import_mesh(path: Path, *, scale: float = 1.0, mass: float = 0.1, friction: float = 0.8,
                color: tuple[float, float, float] = (0.5, 0.5, 0.5), name: str | None = None,
                source: str = "", entry: str = "object",
                decompose: DecomposeParams | None = DEFAULT_PARAMS) -> MeshImport:
    """Load, repair, split and decompose a mesh file (``scale``: file units → m).

    ``decompose=None`` gives one convex piece per connected part (the hull). The mesh is
    recentred so that its bounding box is centred in x, y and starts at z = 0. Raises
    :class:`InputError` (``source: entry.mesh: ...``) for a missing or malformed mesh.
    """
    field_ = f"{entry}.mesh"
    if not path.is_file():
        raise InputError(source, field_, f"no such mesh file: {path}")
    if path.suffix.lower() not in (".obj", ".stl"):
        raise InputError(source, field_, f"expected an .obj or .stl file, got {path.name!r}")
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds of errors on bad files
        raise InputError(source, field_, f"could not read {path}: {exc}".splitlines()[0]) \
            from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(source, field_, f"{path} has no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise InputError(source, field_, f"{path} has non-finite vertex coordinates")
    mesh.merge_vertices()  # an STL stores each triangle's corners: join them to find parts
    parts = mesh.split(only_watertight=False, repair=False) or [mesh]  # repairs: below
    if len(parts) > MAX_PARTS:
        raise InputError(source, field_, f"{path} has {len(parts)} parts; at most {MAX_PARTS}")
    volumes = []
    for part in parts:
        try:
            volume = float(part.convex_hull.volume) * scale ** 3
        except Exception:  # noqa: BLE001 - qhull fails on flat parts
            volume = 0.0
        volumes.append(volume if np.isfinite(volume) else 0.0)
    largest = max(volumes)
    if largest < MIN_VOLUME:
        raise InputError(source, field_, f"{path} is flat or degenerate (expected parts with a "
                                         "volume)")
    keep = [vol >= max(MIN_VOLUME, FRAGMENT_FRACTION * largest) for vol in volumes]
    dropped = [vol for vol, k in zip(volumes, keep, strict=True) if not k]
    kept = [p for p, k in zip(parts, keep, strict=True) if k]
    repairs: list[str] = []
    for i, part in enumerate(kept):
        repairs += [f"part {i}: {r}" if len(kept) > 1 else r for r in repair_mesh(part)]
    allv = np.vstack([p.vertices for p in kept]) * scale  # recentre on what is kept
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    shift = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    solid = all(p.is_watertight for p in kept)
    mesh_volume = float(sum(abs(p.volume) for p in kept)) * scale ** 3 if solid else None
    seconds: float = 0.0
    cached: bool | None = None
    visual: tuple[Piece, ...] = ()
    if decompose is None:
        pieces = [Piece("mesh", (), vertices=np.asarray(p.vertices, float) * scale + shift,
                        faces=np.asarray(p.faces, np.int32)) for p in kept]
    else:
        shapes = [(np.asarray(p.vertices, float), np.asarray(p.faces, np.int32)) for p in kept]
        result = decompose_parts(shapes, decompose, file_hash(path))
        seconds, cached = result.seconds, result.cached
        pieces = [_hull_piece(v * scale + shift) for ps in result.pieces for v in ps]
        if len(pieces) > len(kept):  # something was concave: draw the whole mesh
            whole: Any = trimesh.util.concatenate(kept)
            visual = (Piece("mesh", (), vertices=np.asarray(whole.vertices, np.float64) * scale
                            + shift, faces=np.asarray(whole.faces, np.int32)),)
    what = (f"user mesh {path.name} ({len(pieces)} convex pieces of {len(kept)} parts)")
    obj = ObjectDef(name or path.stem, tuple(pieces), mass, friction, color, what,
                    frozenset({"mesh"}), visual=visual)
    return MeshImport(obj, len(kept), dropped, largest, repairs, mesh_volume, seconds, cached)


def _hull_piece(vertices: np.ndarray) -> Piece:
    from scipy.spatial import ConvexHull

    hull = ConvexHull(vertices)
    v = vertices[hull.vertices]
    index = np.full(len(vertices), -1)
    index[hull.vertices] = np.arange(len(hull.vertices))
    return Piece("mesh", (), vertices=v, faces=index[hull.simplices].astype(np.int32))
