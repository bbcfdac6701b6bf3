"""Edges of mesh geoms: sharp edges (dihedral angle above a threshold, so the diagonals of
coplanar triangles are no edges) and silhouette edges (between a front- and a back-facing face),
chained into polylines.

MuJoCo stores mesh vertices in the geom frame (``model.mesh_vert`` with ``geom_xpos``/
``geom_xmat`` giving world coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ega.vision_backends.oracle.curves import CurveCollector, sample_polyline

FloatArray = NDArray[np.float64]
WELD = 1e-6
"""Vertices closer than this are merged before the topology is built [m]."""


@dataclass(frozen=True, eq=False)
class MeshTopology:
    """The edge structure of one mesh, in its geom frame.

    Attributes:
        vertices: (V, 3) welded vertices [m].
        face_normal: (F, 3) unit normals; face_centre: (F, 3) centroids [m].
        edges: (E, 2) vertex indices; face_a, face_b: (E,) the two faces (face_b = −1 on a
            boundary); dihedral: (E,) angle between the two face normals [rad] (π on a boundary).
    """

    vertices: FloatArray
    face_normal: FloatArray
    face_centre: FloatArray
    edges: NDArray[np.int64]
    face_a: NDArray[np.int64]
    face_b: NDArray[np.int64]
    dihedral: FloatArray


def mesh_topology(vertices: NDArray, faces: NDArray) -> MeshTopology:
    """Weld ``vertices`` (V, 3), drop degenerate ``faces`` (F, 3), pair faces along edges."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    key = np.round(v / WELD).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    v = v[first]
    f = inverse.reshape(-1)[np.asarray(faces, dtype=np.int64).reshape(-1, 3)]
    cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area2 = np.linalg.norm(cross, axis=1)
    keep = area2 > 1e-14
    f, cross, area2 = f[keep], cross[keep], area2[keep]
    normal = cross / area2[:, None]
    centre = v[f].mean(axis=1)
    pairs = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(len(f)), 3)
    pairs.sort(axis=1)
    edges, inv, counts = np.unique(pairs, axis=0, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    order = np.argsort(inv, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    face_a = owner[order[starts]]
    second = np.where(counts > 1, order[np.minimum(starts + 1, len(order) - 1)], -1)
    face_b = np.where(counts > 1, owner[np.maximum(second, 0)], -1)
    cosang = np.einsum("ij,ij->i", normal[face_a], normal[np.maximum(face_b, 0)])
    dihedral = np.where(face_b >= 0, np.arccos(np.clip(cosang, -1.0, 1.0)), np.pi)
    return MeshTopology(v, normal, centre, edges, face_a, face_b, dihedral)


def mesh_edge_selection(topo: MeshTopology, c_local: FloatArray, sharp_angle: float
                        ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Indices of the edges seen from camera centre ``c_local`` (geom frame) [m]: (sharp edges
    with at least one front-facing face and boundary edges, the other silhouette edges)."""
    front = np.einsum("ij,ij->i", topo.face_normal, c_local - topo.face_centre) > 0
    fa, fb = front[topo.face_a], np.where(topo.face_b >= 0, front[np.maximum(topo.face_b, 0)],
                                          False)
    boundary = topo.face_b < 0
    sharp = ((topo.dihedral > sharp_angle) & (fa | fb)) | boundary
    silhouette = ~sharp & ~boundary & (fa != fb)
    return np.flatnonzero(sharp), np.flatnonzero(silhouette)


def chain_edges(vertices: FloatArray, edges: NDArray[np.int64], max_turn: float
                ) -> list[tuple[list[int], list[int], bool]]:
    """Link edges (S, 2) into chains through vertices shared by exactly two of them where the
    direction turns by at most ``max_turn`` [rad].

    Returns (vertex sequence, edge sequence, closed) per chain.
    """
    adjacency: dict[int, list[int]] = {}
    for e, (a, b) in enumerate(edges.tolist()):
        adjacency.setdefault(a, []).append(e)
        adjacency.setdefault(b, []).append(e)
    cos_max = np.cos(max_turn)
    used = np.zeros(len(edges), dtype=bool)

    def other(e: int, v: int) -> int:
        a, b = edges[e]
        return int(b if a == v else a)

    def step(v: int, e_in: int) -> int | None:
        nbrs = adjacency[v]
        if len(nbrs) != 2:
            return None
        e_next = nbrs[0] if nbrs[1] == e_in else nbrs[1]
        d_in = vertices[v] - vertices[other(e_in, v)]
        d_out = vertices[other(e_next, v)] - vertices[v]
        cos = float(d_in @ d_out) / (np.linalg.norm(d_in) * np.linalg.norm(d_out) + 1e-300)
        return e_next if cos >= cos_max else None

    chains = []
    for e0 in range(len(edges)):
        if used[e0]:
            continue
        used[e0] = True
        a, b = (int(x) for x in edges[e0])
        verts, es, closed = [a, b], [e0], False
        v, e = b, e0
        while (nxt := step(v, e)) is not None:
            if nxt == e0:
                closed = True
                break
            if used[nxt]:
                break
            used[nxt] = True
            v = other(nxt, v)
            verts.append(v)
            es.append(nxt)
            e = nxt
        if closed:
            verts.pop()  # the last vertex repeats the first
        else:
            v, e = a, e0
            while (nxt := step(v, e)) is not None and not used[nxt]:
                used[nxt] = True
                v = other(nxt, v)
                verts.insert(0, v)
                es.insert(0, nxt)
                e = nxt
        chains.append((verts, es, closed))
    return chains


def mesh_edges(geom: int, topo: MeshTopology, p: FloatArray, R: FloatArray, C: FloatArray,
               sharp_angle: float, max_turn: float, silhouette_max_turn: float, spacing: float,
               out: CurveCollector) -> None:
    """Add the sharp and the silhouette edge chains of a mesh geom at pose (p, R) seen from C.

    Sharp chains turn by at most ``max_turn`` per vertex [rad]. Silhouettes of a tessellated
    curved surface zig-zag across the triangles: their chains may turn by up to
    ``silhouette_max_turn`` [rad], and their tangents are smoothed (central differences over
    one sample either side), which follows the outline as a camera sees it.
    """
    c_local = R.T @ (C - p)
    sharp, silhouette = mesh_edge_selection(topo, c_local, sharp_angle)
    for selected, turn, smooth in ((sharp, max_turn, False),
                                   (silhouette, silhouette_max_turn, True)):
        if len(selected) == 0:
            continue
        for verts, es, closed in chain_edges(topo.vertices, topo.edges[selected], turn):
            points, tangents, seg = sample_polyline(topo.vertices[verts], closed, spacing)
            if len(points) == 0:
                continue
            if smooth and len(points) > 2:
                tangents = _smoothed_tangents(points, closed)
            edge = selected[np.asarray(es)[seg]]
            fa, fb = topo.face_a[edge], topo.face_b[edge]
            fb_or_a = np.where(fb >= 0, fb, fa)
            normals = (topo.face_normal[fa] @ R.T, topo.face_normal[fb_or_a] @ R.T)
            probes = tuple(_probe(topo.face_centre[f], points, tangents) @ R.T
                           for f in (fa, fb_or_a))
            out.add(geom, points @ R.T + p, tangents @ R.T, closed, normals=normals,
                    probes=probes)  # type: ignore[arg-type]


def _smoothed_tangents(points: FloatArray, closed: bool) -> FloatArray:
    """Unit central differences (M, 3) along sampled points (one-sided at open ends)."""
    if closed:
        d = np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0)
    else:
        d = np.gradient(points, axis=0)
    n = np.linalg.norm(d, axis=1, keepdims=True)
    out: FloatArray = np.divide(d, n, out=np.zeros_like(d), where=n > 0)
    return out


def _probe(centre: FloatArray, points: FloatArray, tangents: FloatArray) -> FloatArray:
    """Unit directions from edge points towards face centres, perpendicular to the edge."""
    d = centre - points
    d = d - np.einsum("ij,ij->i", d, tangents)[:, None] * tangents
    n = np.linalg.norm(d, axis=1, keepdims=True)
    return np.divide(d, n, out=np.zeros_like(d), where=n > 0)
