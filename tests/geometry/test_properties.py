"""Property tests: frames are rotations, hypotheses move with the scene, nothing is NaN."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ega.geometry.hypotheses import generate
from ega.geometry.oppositions import Oppositions
from ega.geometry.params import EgaParams
from ega.geometry.synthetic import random_boxes
from ega.primitives import PrimitiveSet


def assert_frames_valid(grasps: Oppositions) -> None:
    assert np.all(np.isfinite(grasps.tcp)) and np.all(np.isfinite(grasps.aperture))
    R = grasps.tcp[:, :3, :3]
    eye = np.broadcast_to(np.eye(3), R.shape)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), eye, atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-9) if len(R) else None
    np.testing.assert_array_equal(grasps.tcp[:, 3], np.broadcast_to([0, 0, 0, 1], (len(R), 4)))


def rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


rigid_motions = st.builds(
    lambda q, t: np.block([[rotation(np.asarray(q)), np.asarray(t)[:, None]],
                           [np.zeros((1, 3)), np.ones((1, 1))]]),
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
        lambda q: np.linalg.norm(q) > 0.1),
    st.lists(st.floats(-5, 5), min_size=3, max_size=3),
)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n_boxes=st.integers(1, 6))
def test_every_tcp_frame_is_orthonormal_and_right_handed(seed, n_boxes):
    hyps = generate(random_boxes(n_boxes, primitives_per_edge=6, seed=seed))
    assert_frames_valid(hyps.oppositions)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n_boxes=st.integers(1, 5), T=rigid_motions)
def test_hypotheses_move_with_the_scene(seed, n_boxes, T):
    prims = random_boxes(n_boxes, primitives_per_edge=6, seed=seed)
    before = generate(prims).oppositions
    after = generate(prims.transformed(T)).oppositions
    assert len(before) == len(after)
    np.testing.assert_array_equal(before.ega, after.ega)
    np.testing.assert_array_equal(before.parents, after.parents)
    np.testing.assert_allclose(after.tcp, T @ before.tcp, atol=1e-8)
    np.testing.assert_allclose(after.aperture, before.aperture, atol=1e-12)


coords = st.integers(-3, 3).map(lambda k: k * 0.02)  # a coarse grid: coincidences are likely
vec3 = st.tuples(coords, coords, coords)
nonzero_dir = st.tuples(st.integers(-1, 1), st.integers(-1, 1), st.integers(-1, 1)).filter(
    any)


@st.composite
def degenerate_sets(draw):
    n = draw(st.integers(0, 12))
    position = np.array(draw(st.lists(vec3, min_size=n, max_size=n)), float).reshape(n, 3)
    direction = np.array(draw(st.lists(nonzero_dir, min_size=n, max_size=n)),
                         float).reshape(n, 3)
    colours = np.array(draw(st.lists(st.sampled_from([0.0, 0.5, 1.0]), min_size=6 * n,
                                     max_size=6 * n)), float).reshape(n, 6)
    labels = draw(st.lists(st.integers(0, 3), min_size=n, max_size=n))
    contours = [[k for k in range(n) if labels[k] == c] for c in range(4)]
    camera = draw(st.one_of(vec3, st.just(tuple(position[0]) if n else (0, 0, 0))))
    return PrimitiveSet.from_arrays(position, direction, contours, camera,
                                    colours[:, :3], colours[:, 3:])


@settings(max_examples=300, deadline=None)
@given(prims=degenerate_sets(), d_max=st.sampled_from([0.0, 0.01, 0.068, 10.0]))
def test_no_nan_for_any_input(prims, d_max):
    with np.errstate(all="raise"):  # not even a warning on the way
        hyps = generate(prims, ega_params=EgaParams(max_aperture=d_max))
    assert_frames_valid(hyps.oppositions)
    assert np.all(np.isfinite(hyps.relations.cop_fraction))
    assert np.all(np.isfinite(hyps.oppositions.normal))
