"""User meshes (STL or OBJ, metres) as objects: one convex piece per connected part."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ega.errors import InputError
from ega.sim.objects import ObjectDef, Piece

MAX_PARTS = 256


def mesh_object(path: Path, *, scale: float = 1.0, mass: float = 0.1, friction: float = 0.8,
                color: tuple[float, float, float] = (0.5, 0.5, 0.5), name: str | None = None,
                source: str = "", entry: str = "object") -> ObjectDef:
    """An object from a mesh file; each connected part becomes a convex piece.

    The mesh is recentred so that its bounding box is centred in x, y and starts at z = 0.
    Raises :class:`InputError` (``source: entry.mesh: ...``) for a missing or malformed mesh.
    """
    field = f"{entry}.mesh"
    if not path.is_file():
        raise InputError(source, field, f"no such mesh file: {path}")
    if path.suffix.lower() not in (".obj", ".stl"):
        raise InputError(source, field, f"expected an .obj or .stl file, got {path.name!r}")
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many kinds of errors on bad files
        raise InputError(source, field, f"could not read {path}: {exc}".splitlines()[0]) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(source, field, f"{path} has no triangles")
    parts = mesh.split(only_watertight=False) or [mesh]
    if len(parts) > MAX_PARTS:
        raise InputError(source, field, f"{path} has {len(parts)} parts; at most {MAX_PARTS}")
    verts = np.asarray(mesh.vertices, float) * scale
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    offset = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    pieces = []
    for k, part in enumerate(parts):
        v = np.asarray(part.vertices, float) * scale + offset
        try:
            volume = float(trimesh.Trimesh(v, part.faces).convex_hull.volume)
        except Exception:
            volume = 0.0
        if not np.isfinite(volume) or volume < 1e-9:
            raise InputError(source, field, f"{path}: part {k} is flat or degenerate "
                             "(expected parts with a volume)")
        pieces.append(Piece("mesh", (), vertices=v, faces=np.asarray(part.faces, np.int32)))
    return ObjectDef(name or path.stem, tuple(pieces), mass, friction, color,
                     f"user mesh {path.name} ({len(pieces)} convex parts)", frozenset({"mesh"}))
