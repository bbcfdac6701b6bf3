"""Occlusion: an edge hidden behind another box is absent; the parts that stick out remain."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ega.vision_backends.oracle import OracleParams, make_backend

from .worlds import box_edges_world, build, capture, point_segment_distance

FRONT = dict(centre=(0.0, -0.1, 0.08), half=(0.03, 0.02, 0.08))
BACK = dict(centre=(0.0, 0.1, 0.03), half=(0.08, 0.03, 0.03))


def _box(name, centre, half, rgba):
    c, h = centre, half
    return (f'<body pos="{c[0]} {c[1]} {c[2]}"><geom name="{name}" type="box" '
            f'size="{h[0]} {h[1]} {h[2]}" rgba="{rgba}"/></body>')


@pytest.fixture(scope="module")
def occluded_world():
    xml = _box("front", **FRONT, rgba="0.1 0.3 0.8 1") + _box("back", **BACK, rgba="0.8 0.1 0.1 1")
    model, data = build(xml, eye=(0.0, -0.7, 0.35), target=(0.0, 0.0, 0.05))
    return model, data, capture(model, data)


@pytest.fixture(scope="module", params=["ray", "depth"])
def occluded(request, occluded_world):
    model, data, cap = occluded_world
    return model, data, cap, make_backend(OracleParams(visibility=request.param)).perceive(cap)


def _hidden(model, data, C, points, geom):
    """True where the ray from C to a point hits another geom first (ground truth by ray)."""
    out = []
    gid = np.zeros(1, dtype=np.int32)
    for X in points:
        v = X - C
        dist = mujoco.mj_ray(model, data, C, v / np.linalg.norm(v), None, 1, -1, gid)
        out.append(gid[0] != geom and 0 <= dist < np.linalg.norm(v) - 1e-3)
    return np.array(out)


def test_hidden_part_of_an_edge_is_absent(occluded):
    model, data, cap, prims = occluded
    C = cap.calibration.left.position
    back = model.geom("back").id
    # the top front edge of the back box: its middle is behind the front box
    a, b, _, _ = next(e for e in box_edges_world(BACK["centre"], BACK["half"])
                      if np.allclose(e[0][1:], [0.07, 0.06])
                      and np.allclose(e[1][1:], [0.07, 0.06]))
    t = np.linspace(0.02, 0.98, 97)
    points = a + t[:, None] * (b - a)
    hidden = _hidden(model, data, C, points, back)
    assert 10 < hidden.sum() < len(points) - 20  # the scene really occludes part of the edge
    near = point_segment_distance(prims.position, a, b) < 0.002
    assert near.sum() > 5
    on_edge = (prims.position[near] - a) @ (b - a) / np.linalg.norm(b - a) ** 2
    nearest = np.abs(on_edge[:, None] - t[None]).argmin(axis=1)
    # away from the occluding boundary (two 1 mm steps of t either side), the hidden part has
    # no primitive and the visible parts are covered
    deep_hidden = np.convolve(hidden, np.ones(5), "same") == 5
    deep_visible = np.convolve(~hidden, np.ones(5), "same") == 5
    assert not np.any(deep_hidden[nearest])
    length = np.linalg.norm(b - a)
    covered = (np.abs(t[:, None] - on_edge[None]) * length < 0.006).any(axis=1)
    assert np.all(covered[deep_visible])


def test_every_primitive_is_visible_by_ray(occluded):
    model, data, cap, prims = occluded
    C = cap.calibration.left.position
    gid = np.zeros(1, dtype=np.int32)
    blocked = 0
    for X in prims.position:
        v = X - C
        dist = mujoco.mj_ray(model, data, C, v / np.linalg.norm(v), None, 1, -1, gid)
        blocked += dist < np.linalg.norm(v) - 0.004  # something clearly in front
    assert blocked <= 0.02 * len(prims)
