"""Repair of scanned meshes where trimesh can: duplicate vertices, degenerate and duplicate
faces, inconsistent winding, inverted normals, small holes."""

from __future__ import annotations

from typing import Any

import numpy as np


def repair_mesh(mesh: Any) -> list[str]:
    """Repair a ``trimesh.Trimesh`` in place; return what was done (empty: nothing needed).

    The mesh should be loaded with ``process=False`` so that merged vertices are counted.
    """
    import trimesh

    done: list[str] = []
    n = len(mesh.vertices)
    mesh.merge_vertices()
    if len(mesh.vertices) < n:
        done.append(f"merged {n - len(mesh.vertices)} duplicate vertices")
    n = len(mesh.faces)
    keep = mesh.nondegenerate_faces() & _first_of_duplicates(mesh.faces)
    if not keep.all():
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
        done.append(f"removed {n - len(mesh.faces)} degenerate or duplicate faces")
    if not mesh.is_winding_consistent:
        trimesh.repair.fix_winding(mesh)
        done.append("made the winding consistent")
    if not mesh.is_watertight:
        open_edges = _open_edges(mesh)
        trimesh.repair.fill_holes(mesh)
        left = _open_edges(mesh)
        if left < open_edges:
            done.append("filled holes" + ("" if left == 0 else
                                          f" ({left} open edges left: not watertight)"))
    if mesh.is_watertight and mesh.volume < 0:
        mesh.invert()
        done.append("turned inverted normals outwards")
    return done


def _first_of_duplicates(faces: np.ndarray) -> np.ndarray:
    key = np.sort(np.asarray(faces), axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    keep = np.zeros(len(faces), bool)
    keep[first] = True
    return keep


def _open_edges(mesh: Any) -> int:
    """Edges used by one face only."""
    import trimesh

    return int(len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)))
