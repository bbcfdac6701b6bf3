"""User meshes (STL or OBJ, metres) as objects: one convex piece per connected part.

Scans come with stray fragments (a few triangles beside the object): a part whose convex
hull has less than :data:`FRAGMENT_FRACTION` of the largest part's volume, or no volume at
all, is dropped with a one-line warning saying how many and how big, as long as a part with a
volume remains.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ega.errors import InputError
from ega.sim.objects import ObjectDef, Piece

MAX_PARTS = 256
FRAGMENT_FRACTION = 0.01
"""A part whose convex-hull volume is below this fraction of the largest part's is a stray
fragment of the scan, not part of the object [-]."""
MIN_VOLUME = 1e-9
"""Convex hulls below this volume are flat or degenerate [m³]."""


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
    shapes, volumes = [], []
    for part in parts:
        v = np.asarray(part.vertices, float) * scale
        try:
            volume = float(trimesh.Trimesh(v, part.faces).convex_hull.volume)
        except Exception:  # noqa: BLE001 - qhull fails on flat parts
            volume = 0.0
        shapes.append((v, np.asarray(part.faces, np.int32)))
        volumes.append(volume if np.isfinite(volume) else 0.0)
    largest = max(volumes)
    if largest < MIN_VOLUME:
        raise InputError(source, field, f"{path} is flat or degenerate (expected parts with a "
                                        "volume)")
    keep = [vol >= max(MIN_VOLUME, FRAGMENT_FRACTION * largest) for vol in volumes]
    if not all(keep):
        dropped = [vol for vol, k in zip(volumes, keep, strict=True) if not k]
        warnings.warn(f"{path.name}: dropped {len(dropped)} stray fragment(s) of the mesh, the "
                      f"largest {max(dropped) * 1e6:.3g} cm³ (the object's largest part: "
                      f"{largest * 1e6:.3g} cm³)", UserWarning, stacklevel=2)
    kept = [(v, f) for (v, f), k in zip(shapes, keep, strict=True) if k]
    allv = np.vstack([v for v, _ in kept])  # recentre on what is kept
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    shift = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    pieces = [Piece("mesh", (), vertices=v + shift, faces=f) for v, f in kept]
    return ObjectDef(name or path.stem, tuple(pieces), mass, friction, color,
                     f"user mesh {path.name} ({len(pieces)} convex parts)", frozenset({"mesh"}))
