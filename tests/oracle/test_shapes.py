"""The oracle on every geom type: cylinder rims and silhouettes, sphere and capsule outlines,
mesh edges without triangulation diagonals, and objects made of several pieces (no seams)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ega.vision_backends.oracle import make_backend

from .worlds import box_edges_world, build, capture, point_segment_distance

TOL = 0.002
SIN_TOL = math.sin(math.radians(2.0))
CYL = dict(c=np.array([-0.15, 0.0, 0.05]), r=0.03, h=0.05)
SPHERE = dict(c=np.array([0.15, 0.0, 0.03]), r=0.03)
CAPSULE = dict(c=np.array([0.0, 0.2, 0.02]), r=0.02, h=0.05)  # axis along world x
MESH_BOX = dict(c=np.array([0.0, 0.0, 0.03]), half=np.array([0.04, 0.03, 0.03]))
RING = dict(c=np.array([0.15, 0.2, 0.0]), r=0.033, n=16, height=0.09, wall=0.004)
PRISM = dict(c=np.array([-0.17, 0.2, 0.04]), r=0.03, h=0.04, n=32)  # a tessellated cylinder


def _box_mesh_xml() -> str:
    hx, hy, hz = MESH_BOX["half"]
    v = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    # two triangles per face (outward winding), so the diagonals are mesh edges
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return ('<mesh name="mbox" vertex="' + " ".join(f"{x} {y} {z}" for x, y, z in v)
            + '" face="' + " ".join(f"{a} {b} {c}" for a, b, c in faces) + '"/>')


def _prism_mesh_xml() -> str:
    r, h, n = PRISM["r"], PRISM["h"], PRISM["n"]
    phi = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    v = [(x, y, -h) for x, y in ring] + [(x, y, h) for x, y in ring] + [(0, 0, -h), (0, 0, h)]
    faces = []
    for k in range(n):
        j = (k + 1) % n
        faces += [(k, j, n + j), (k, n + j, n + k), (2 * n, j, k), (2 * n + 1, n + k, n + j)]
    return ('<mesh name="prism" vertex="' + " ".join(f"{x} {y} {z}" for x, y, z in v)
            + '" face="' + " ".join(f"{a} {b} {c}" for a, b, c in faces) + '"/>')


def _ring_xml() -> str:
    c, r, n, h, wall = RING["c"], RING["r"], RING["n"], RING["height"], RING["wall"]
    half_w = r * math.tan(math.pi / n) * 1.08 + 0.5 * wall * math.tan(math.pi / n)
    geoms = []
    for k in range(n):
        phi = 2 * math.pi * k / n
        geoms.append(f'<geom type="box" size="{wall / 2} {half_w} {h / 2}" '
                     f'pos="{r * math.cos(phi)} {r * math.sin(phi)} {h / 2}" '
                     f'euler="0 0 {math.degrees(phi)}" rgba="0.2 0.7 0.2 1"/>')
    geoms.append(f'<geom type="cylinder" size="{r} 0.0025" pos="0 0 0.0025" '
                 'rgba="0.2 0.7 0.2 1"/>')
    return f'<body pos="{c[0]} {c[1]} {c[2]}">' + "".join(geoms) + "</body>"


@pytest.fixture(scope="module")
def shapes():
    cyl, sph, cap, mb = CYL, SPHERE, CAPSULE, MESH_BOX
    bodies = (
        f'<body pos="{cyl["c"][0]} {cyl["c"][1]} {cyl["c"][2]}"><geom name="cyl" type="cylinder" '
        f'size="{cyl["r"]} {cyl["h"]}" rgba="0.8 0.1 0.1 1"/></body>'
        f'<body pos="{sph["c"][0]} {sph["c"][1]} {sph["c"][2]}"><geom name="sphere" '
        f'type="sphere" size="{sph["r"]}" rgba="0.1 0.2 0.8 1"/></body>'
        f'<body pos="{cap["c"][0]} {cap["c"][1]} {cap["c"][2]}"><geom name="capsule" '
        f'type="capsule" size="{cap["r"]} {cap["h"]}" euler="0 90 0" rgba="0.9 0.6 0.1 1"/>'
        f'</body>'
        f'<body pos="{mb["c"][0]} {mb["c"][1]} {mb["c"][2]}"><geom name="mbox" type="mesh" '
        f'mesh="mbox" rgba="0.9 0.9 0.2 1"/></body>' + _ring_xml()
        + f'<body pos="{PRISM["c"][0]} {PRISM["c"][1]} {PRISM["c"][2]}"><geom type="mesh" '
        'mesh="prism" rgba="0.6 0.2 0.7 1"/></body>'
    )
    model, data = build(bodies, eye=(0.1, -0.55, 0.55), target=(0.0, 0.08, 0.03),
                        assets=_box_mesh_xml() + _prism_mesh_xml())
    cap = capture(model, data)
    return cap, make_backend().perceive(cap)


def _near(prims, centre, radius):
    return np.linalg.norm(prims.position - centre, axis=1) < radius


def test_cylinder_rims_and_silhouettes(shapes):
    cap, prims = shapes
    C = cap.calibration.left.position
    c, r, h = CYL["c"], CYL["r"], CYL["h"]
    sel = _near(prims, c, 0.09)
    X, d = prims.position[sel], prims.direction[sel]
    rel = X - c
    rho = np.hypot(rel[:, 0], rel[:, 1])
    radial = np.column_stack([rel[:, :2] / rho[:, None], np.zeros(len(X))])
    rim = np.minimum(np.abs(rel[:, 2] - h), np.abs(rel[:, 2] + h)) < TOL
    on_rim = rim & (np.abs(rho - r) < TOL) & (np.abs(d[:, 2]) < SIN_TOL) & \
        (np.abs(np.einsum("ij,ij->i", d, radial)) < SIN_TOL)
    view = C - X
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    on_side = (np.abs(rho - r) < TOL) & (np.abs(d[:, 2]) > math.cos(math.radians(2))) & \
        (np.abs(np.einsum("ij,ij->i", view, radial)) < SIN_TOL)
    assert np.all(on_rim | on_side)
    assert on_rim.sum() > 40 and on_side.sum() > 25  # top rim, front half of the bottom, sides


def test_sphere_outline(shapes):
    cap, prims = shapes
    C = cap.calibration.left.position
    c, r = SPHERE["c"], SPHERE["r"]
    sel = _near(prims, c, 0.04)
    X, d = prims.position[sel], prims.direction[sel]
    n = (X - c) / np.linalg.norm(X - c, axis=1, keepdims=True)
    view = (C - X) / np.linalg.norm(C - X, axis=1, keepdims=True)
    assert sel.sum() > 20
    assert np.all(np.abs(np.linalg.norm(X - c, axis=1) - r) < TOL)
    assert np.all(np.abs(np.einsum("ij,ij->i", n, view)) < SIN_TOL)  # the ray grazes the sphere
    assert np.all(np.abs(np.einsum("ij,ij->i", d, n)) < SIN_TOL)
    assert np.all(np.abs(np.einsum("ij,ij->i", d, view)) < SIN_TOL)


def test_capsule_outline(shapes):
    cap, prims = shapes
    C = cap.calibration.left.position
    c, r, h = CAPSULE["c"], CAPSULE["r"], CAPSULE["h"]
    sel = _near(prims, c, h + r + 0.01)
    X, d = prims.position[sel], prims.direction[sel]
    t = np.clip(X[:, 0] - c[0], -h, h)
    axis_point = c + t[:, None] * np.array([1.0, 0.0, 0.0])
    n = (X - axis_point) / np.linalg.norm(X - axis_point, axis=1, keepdims=True)
    view = (C - X) / np.linalg.norm(C - X, axis=1, keepdims=True)
    assert sel.sum() > 30
    assert np.all(np.abs(np.linalg.norm(X - axis_point, axis=1) - r) < TOL)
    assert np.all(np.abs(np.einsum("ij,ij->i", n, view)) < SIN_TOL)
    assert np.all(np.abs(np.einsum("ij,ij->i", d, n)) < SIN_TOL)


def test_mesh_box_has_the_box_edges_and_no_diagonals(shapes):
    cap, prims = shapes
    C = cap.calibration.left.position
    sel = _near(prims, MESH_BOX["c"], 0.07)
    edges = box_edges_world(MESH_BOX["c"], MESH_BOX["half"])
    dist = np.stack([point_segment_distance(prims.position[sel], a, b) for a, b, _, _ in edges])
    k = dist.argmin(axis=0)
    assert dist.min(axis=0).max() < TOL
    axis = np.stack([(b - a) / np.linalg.norm(b - a) for a, b, _, _ in edges])[k]
    cos = np.abs(np.einsum("ij,ij->i", prims.direction[sel], axis))
    assert np.all(cos > math.cos(math.radians(2)))
    seen = {e for e, (a, b, n1, n2) in enumerate(edges)
            if (C - (a + b) / 2) @ n1 > 0 or (C - (a + b) / 2) @ n2 > 0}
    assert set(np.unique(k).tolist()) == seen


def test_pieces_of_one_body_leave_no_seams(shapes):
    """A cup wall of 16 overlapping boxes: its vertical primitives are only the two outline
    lines (where the wall turns away from the camera), not the 16 joints between the boxes."""
    cap, prims = shapes
    C = cap.calibration.left.position
    c = RING["c"]
    rel = prims.position - c
    rho = np.hypot(rel[:, 0], rel[:, 1])
    sel = (rho < RING["r"] + 0.01) & (rel[:, 2] > -0.005) & (rel[:, 2] < RING["height"] + 0.005)
    vertical = sel & (np.abs(prims.direction[:, 2]) > 0.9)
    assert vertical.sum() >= 2 * 12  # both outlines, most of their 90 mm
    radial = np.column_stack([rel[:, :2] / rho[:, None], np.zeros(len(rel))])[vertical]
    view = C - prims.position[vertical]
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    # the polygonal wall's outline lies within half a box width (11.25°) of the true tangent
    assert np.all(np.abs(np.einsum("ij,ij->i", radial, view)) < math.sin(math.radians(12)))
    # rims: the 32 top edges of the 16 boxes link into two loops (outer and inner rim), each
    # cut into quarter turns
    top = sel & (np.abs(rel[:, 2] - RING["height"]) < TOL)
    assert top.sum() > 80
    rim_contours = [k for k, cont in enumerate(prims.contours) if np.all(top[cont])]
    assert 8 <= len(rim_contours) <= 10
    assert sum(len(prims.contours[k]) for k in rim_contours) >= 0.95 * top.sum()


def test_tessellated_mesh_cylinder(shapes):
    """Rims chained across the 32 polygon sides and cut into quarter arcs; one outline line per
    side; no edges between the (nearly coplanar) side faces or on the quad diagonals."""
    cap, prims = shapes
    C = cap.calibration.left.position
    c, r, h, n = PRISM["c"], PRISM["r"], PRISM["h"], PRISM["n"]
    rel = prims.position - c
    rho = np.hypot(rel[:, 0], rel[:, 1])
    sel = (rho < r + 0.005) & (np.abs(rel[:, 2]) < h + 0.005)
    d = prims.direction
    rim = sel & (np.abs(np.abs(rel[:, 2]) - h) < 1e-6) & (rho > r * math.cos(math.pi / n) - 1e-6)
    vertical = sel & (np.abs(d[:, 2]) > 1 - 1e-9) & (np.abs(rho - r) < 1e-6)
    assert np.all((rim | vertical)[sel])
    assert np.all(np.abs(d[rim, 2]) < 1e-9)
    radial = np.column_stack([rel[:, :2] / rho[:, None], np.zeros(len(rel))])[vertical]
    view = C - prims.position[vertical]
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    assert np.all(np.abs(np.einsum("ij,ij->i", radial, view)) < math.sin(2 * math.pi / n))
    assert vertical.sum() >= 2 * 14
    top = [k for k, cont in enumerate(prims.contours) if np.all(rim[cont] & (rel[cont, 2] > 0))]
    assert 4 <= len(top) <= 5  # the full top rim: one loop cut into quarter turns
    assert sum(len(prims.contours[k]) for k in top) >= 0.95 * 2 * np.pi * r / 0.005
