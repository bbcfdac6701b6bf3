"""The accuracy and agreement measures themselves, on hand-made primitive sets (no simulator)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ega.bench.agreement import agreement, has_match, rotation_angles
from ega.bench.edge_errors import by_band, edge_errors
from ega.geometry.oppositions import Oppositions
from ega.primitives import PrimitiveSet

C = np.zeros(3)


def _line_truth(z: float = 1.0, spacing: float = 0.001) -> PrimitiveSet:
    """True edge: the segment x ∈ [−0.1, 0.1] at y = 0, depth z, sampled every ``spacing``."""
    x = np.arange(-0.1, 0.1 + 1e-9, spacing)
    pos = np.column_stack([x, np.zeros_like(x), np.full_like(x, z)])
    return PrimitiveSet.from_arrays(pos, np.tile([1.0, 0, 0], (len(x), 1)),
                                    [np.arange(len(x))], C)


def _prims(pos, direction) -> PrimitiveSet:
    pos = np.asarray(pos, float).reshape(-1, 3)
    return PrimitiveSet.from_arrays(pos, np.asarray(direction, float).reshape(-1, 3), [], C)


def test_distance_is_to_the_polyline_not_the_samples() -> None:
    truth = _line_truth(spacing=0.004)
    # halfway between two samples, 3 mm off the edge: 3 mm (the samples are 3.6 mm away)
    e = edge_errors(_prims([[0.002, 0.003, 1.0]], [[1, 0, 0]]), truth, C)
    assert e.distance[0] == pytest.approx(0.003, abs=1e-9)
    assert e.angle[0] == pytest.approx(0.0, abs=1e-7)
    assert e.range[0] == pytest.approx(math.hypot(0.002, 1.0), abs=1e-9)


def test_orientation_error_is_axial() -> None:
    truth = _line_truth()
    d = [[math.cos(math.radians(20)), math.sin(math.radians(20)), 0]]
    a = edge_errors(_prims([[0.0, 0.0, 1.0]], d), truth, C).angle[0]
    b = edge_errors(_prims([[0.0, 0.0, 1.0]], -np.asarray(d)), truth, C).angle[0]
    assert math.degrees(a) == pytest.approx(20.0, abs=1e-6)
    assert a == pytest.approx(b)


def test_isolated_samples_and_beyond_the_end() -> None:
    lone = PrimitiveSet.from_arrays([[0.5, 0.0, 1.0]], [[0, 1.0, 0]], [], C)
    truth = _line_truth()
    both = PrimitiveSet.from_arrays(np.vstack([truth.position, lone.position]),
                                    np.vstack([truth.direction, lone.direction]),
                                    truth.contours, C)
    e = edge_errors(_prims([[0.5, 0.0, 1.01], [0.11, 0.0, 1.0]], [[0, 1, 0], [1, 0, 0]]),
                    both, C)
    assert e.distance[0] == pytest.approx(0.01) and e.angle[0] == pytest.approx(0.0)
    assert e.distance[1] == pytest.approx(0.01, abs=1e-9)  # 1 cm past the segment's end


def test_bands_split_by_true_range() -> None:
    near, far = _line_truth(0.8), _line_truth(1.3)
    truth = PrimitiveSet.from_arrays(np.vstack([near.position, far.position]),
                                     np.vstack([near.direction, far.direction]),
                                     [near.contours[0], far.contours[0] + len(near)], C)
    pos = [[0.0, 0.002, 0.8], [0.01, 0.004, 0.8], [0.0, 0.008, 1.3]]
    table = by_band(edge_errors(_prims(pos, [[1, 0, 0]] * 3), truth, C))
    low, mid, high = table.bands
    assert (low.count, mid.count, high.count, table.total.count) == (2, 0, 1, 3)
    assert low.median_position == pytest.approx(0.003, abs=1e-6)
    assert low.within == 1.0 and high.within == 0.0 and math.isnan(mid.median_position)
    assert table.total.as_dict()["band"] == "all"


def _grasps(positions, ega=1, yaw_deg=0.0) -> Oppositions:
    n = len(positions)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    R = np.array([[c, -s, 0], [-s, -c, 0], [0, 0, -1.0]])  # Z down, right-handed
    tcp = np.tile(np.eye(4), (n, 1, 1))
    tcp[:, :3, :3] = R
    tcp[:, :3, 3] = positions
    z = np.zeros
    return Oppositions(tcp=tcp, aperture=z(n), sense=np.ones(n, np.int8),
                       ega=np.full(n, ega, np.int8), parents=z((n, 2), np.int64),
                       contours=z((n, 2), np.int64), normal=z((n, 3)), parent_distance=z(n),
                       source=np.arange(n))


def test_rotation_angle_uses_the_finger_symmetry() -> None:
    a, b = _grasps([[0, 0, 0]]), _grasps([[0, 0, 0]], yaw_deg=180.0)
    assert rotation_angles(a.tcp[:, :3, :3], b.tcp[:, :3, :3])[0, 0] == pytest.approx(0, abs=1e-6)
    c = _grasps([[0, 0, 0]], yaw_deg=10.0)
    assert math.degrees(rotation_angles(a.tcp[:, :3, :3], c.tcp[:, :3, :3])[0, 0]) == \
        pytest.approx(10.0, abs=1e-6)


def test_match_needs_type_position_and_rotation() -> None:
    a = _grasps([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0]])
    b = Oppositions(**{**_grasps([[0.01, 0, 0], [0.1, 0.02, 0]]).__dict__})
    rotated = _grasps([[0.2, 0, 0]], yaw_deg=20.0)
    other_type = _grasps([[0.3, 0, 0]], ega=3)
    from ega.geometry.oppositions import concatenate

    pool = concatenate([b, rotated, other_type])
    assert has_match(a, pool).tolist() == [True, False, False, False]
    ag = agreement(a, pool, k=2)
    assert ag.a_in_b == 0.5 and ag.count_a == 4 and ag.count_b == 4
    assert agreement(a, a).a_in_b == 1.0 == agreement(a, a).b_in_a
    assert math.isnan(agreement(Oppositions.empty(), a).a_in_b)
