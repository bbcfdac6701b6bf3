"""The oracle on a single box: geometry, visibility, colour sides, contours, file round trip."""

from __future__ import annotations

import numpy as np

from ega.io.primitives_file import read_primitives, write_primitives

from .conftest import BOX_CENTRE, BOX_HALF
from .worlds import box_edges_world, point_segment_distance

POS_TOL = 0.002  # [m]
ANGLE_TOL = np.radians(2.0)


def _visible_edges(camera_position):
    """Ground-truth box edges with at least one face towards the camera (nothing occludes a
    lone convex box except itself)."""
    out = []
    for a, b, n1, n2 in box_edges_world(BOX_CENTRE, BOX_HALF):
        mid = 0.5 * (a + b)
        if (camera_position - mid) @ n1 > 0 or (camera_position - mid) @ n2 > 0:
            out.append((a, b, n1, n2))
    return out


def _nearest_edge(prims, edges):
    dist = np.stack([point_segment_distance(prims.position, a, b) for a, b, _, _ in edges])
    return dist.argmin(axis=0), dist.min(axis=0)


def test_every_primitive_lies_on_a_visible_edge(box_world, box_prims):
    prims = box_prims
    edges = _visible_edges(prims.camera_position)
    assert len(edges) == 9  # top 4, and the 5 edges of the two side faces seen
    k, dist = _nearest_edge(prims, edges)
    assert dist.max() < POS_TOL
    axis = np.stack([(b - a) / np.linalg.norm(b - a) for a, b, _, _ in edges])[k]
    angle = np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", prims.direction, axis)), -1, 1))
    assert angle.max() < ANGLE_TOL


def test_every_visible_edge_is_covered(box_prims):
    prims = box_prims
    edges = _visible_edges(prims.camera_position)
    k, _ = _nearest_edge(prims, edges)
    for e, (a, b, _, _) in enumerate(edges):
        length = np.linalg.norm(b - a)
        t = np.sort((prims.position[k == e] - a) @ (b - a) / length)
        assert len(t) >= 3, f"edge {e} has {len(t)} primitives"
        gaps = np.diff(np.r_[0.0, t, length])
        assert gaps.max() < 2.5 * 0.005, f"edge {e} has a gap of {gaps.max():.4f} m"


def test_pixels_are_the_left_projections(box_world, box_prims):
    camera = box_world[2].calibration.left
    np.testing.assert_allclose(box_prims.pixel, camera.project(box_prims.position), atol=1e-6)


def test_colour_side_towards_the_top_centre_is_the_box_colour(box_prims):
    prims = box_prims
    top = np.abs(prims.position[:, 2] - 2 * BOX_HALF[2]) < 1e-3
    assert top.sum() > 20
    centre = BOX_CENTRE + np.array([0, 0, BOX_HALF[2]])
    s = prims.side_normals()[top]
    inward_left = np.einsum("ij,ij->i", s, centre - prims.position[top]) > 0
    inner = np.where(inward_left[:, None], prims.color_left[top], prims.color_right[top])
    outer = np.where(inward_left[:, None], prims.color_right[top], prims.color_left[top])
    # the box colour (shaded): clearly red everywhere, pure near the middle of an edge (the
    # patches of a sample next to a corner may reach over the neighbouring edge in the image)
    assert np.all(inner[:, 0] - inner[:, 1:].max(axis=1) > 0.4), inner
    ends = np.zeros(len(prims), dtype=bool)
    for c in prims.contours:
        ends[c[[0, -1]]] = True
    inner_mid = inner[~ends[top]]
    assert np.all(inner_mid[:, 0] > 0.6) and np.all(inner_mid[:, 1:] < 0.2), inner_mid
    # outside a top edge: the grey floor (far edges), a darker side face (near edges), or a mix
    # where a side face is seen at a grazing angle — never the top's colour
    mid = ~ends[top]
    outer, inner = outer[mid], inner[mid]
    assert np.all(np.linalg.norm(outer - inner, axis=1) / np.sqrt(3) > 0.1)
    grey = np.abs(outer[:, 0] - outer[:, 1]) < 0.05
    darker_red = (outer[:, 0] < inner[:, 0] - 0.05) & (outer[:, 1] < 0.2)
    assert grey.sum() > 5 and darker_red.sum() > 5


def test_contours_are_ordered_chains(box_prims):
    prims = box_prims
    assert prims.contour_count == 9
    members = np.concatenate(prims.contours)
    assert len(np.unique(members)) == len(members) == len(prims)
    for c in prims.contours:
        assert len(c) >= 3
        step = np.diff(prims.position[c], axis=0)
        spacing = np.linalg.norm(step, axis=1)
        np.testing.assert_allclose(spacing, 0.005, rtol=0.2)
        along = np.einsum("ij,ij->i", step, prims.direction[c[:-1]]) / spacing
        assert np.all(along > 0.999)  # directions follow the contour order


def test_file_round_trip(box_prims, tmp_path):
    path = tmp_path / "box.json"
    write_primitives(path, box_prims)
    back = read_primitives(path)
    for name in ("position", "direction", "color_left", "color_middle", "color_right", "pixel",
                 "camera_position"):
        np.testing.assert_allclose(getattr(back, name), getattr(box_prims, name), atol=1e-12)
    assert [c.tolist() for c in back.contours] == [c.tolist() for c in box_prims.contours]
