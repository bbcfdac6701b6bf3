"""Faces inferred from closed co-planar contour loops, and how the occupancy map uses them."""

from __future__ import annotations

import numpy as np

from ega.geometry.contours import contour_relations
from ega.geometry.faces import face_points
from ega.geometry.params import RelationParams
from ega.geometry.synthetic import EdgeSceneBuilder, box_top
from ega.robot.occupancy import FACE, FREE, OccupancyParams, build_occupancy

RED, GREY = (0.8, 0.1, 0.1), (0.5, 0.5, 0.5)


def faces_of(prims):
    return face_points(prims, contour_relations(prims, RelationParams()))


def test_a_box_top_is_filled_inside_its_edges():
    prims = box_top(size=(0.06, 0.04), height=0.1)
    f = faces_of(prims)
    assert len(f) > 100
    np.testing.assert_allclose(f[:, 2], 0.1, atol=1e-9)  # in the plane of the top
    assert np.all(np.abs(f[:, 0]) <= 0.03 - 0.003 + 1e-9)  # inside, kept off the edges
    assert np.all(np.abs(f[:, 1]) <= 0.02 - 0.003 + 1e-9)
    assert np.abs(f[:, 0]).max() > 0.02 and np.abs(f[:, 1]).max() > 0.012  # fills it


def test_two_edges_facing_across_a_gap_are_not_a_face():
    # two boxes' facing edges with the floor between them: co-planar and co-colour, not closed
    b = EdgeSceneBuilder(np.array([0.0, 0.0, 1.0]), 0.005)
    b.edge(np.array([0.0, 0.0, 0.0]), np.array([0.06, 0.0, 0.0]), np.array([0.03, 0.02, 0]),
           GREY)
    b.edge(np.array([0.0, 0.04, 0.0]), np.array([0.06, 0.04, 0.0]), np.array([0.03, 0.02, 0]),
           GREY)
    prims = b.build()
    assert contour_relations(prims, RelationParams()).similar.sum() == 1
    assert len(faces_of(prims)) == 0


def test_faces_fill_only_where_the_camera_did_not_see_through():
    from ega.camera import CameraModel
    from ega.surfaces import SeenSurface

    prims = box_top(size=(0.06, 0.06), height=0.1, camera=(0.0, 0.0, 1.0))
    f = faces_of(prims)
    W, H, F = 200, 200, 400.0
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down from 1 m
    T[:3, 3] = (0.0, 0.0, 1.0)
    cam = CameraModel(np.array([[F, 0, W / 2 - 0.5], [0, F, H / 2 - 0.5], [0, 0, 1]]), W, H, T)
    # left half (world x < 0): the camera saw the floor through the "face" (an opening);
    # right half: nothing measured (an untextured lid)
    depth = np.full((H, W), np.nan, dtype=np.float32)
    depth[:, : W // 2] = 1.0
    surface = SeenSurface(depth, cam, "test")
    region = np.array([[-0.05, -0.05, 0.0], [0.05, 0.05, 0.15]])
    grid = build_occupancy(surface, region, prims.position, (), OccupancyParams(), faces=f)
    state = grid.state_at(f)
    left, right = f[:, 0] < -0.004, f[:, 0] > 0.004
    assert np.all(state[left] == FREE)  # measured depth wins: seen through, so free
    assert np.all(state[right] == FACE)
    assert grid.counts()["face"] > 30 and len(grid.occupied_centres()) >= grid.counts()["face"]
