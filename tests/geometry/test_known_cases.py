"""Known-geometry cases checked against the paper's formulas (§3.3, §4.1)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from ega.geometry.contours import contour_relations, parent_primitives
from ega.geometry.hypotheses import generate
from ega.geometry.oppositions import CLOSE, OPEN
from ega.geometry.params import EgaParams, RelationParams
from ega.geometry.plane import common_planes
from ega.geometry.relations import coc, cop
from ega.geometry.synthetic import EdgeSceneBuilder, box_top
from ega.primitives import PrimitiveSet

RED, BLUE, GREY = (0.8, 0.1, 0.1), (0.1, 0.2, 0.9), (0.5, 0.5, 0.5)


def two_edges(a0, a1, b0, b1, camera=(0.0, 0.0, 1.0), inside=RED, inside_b=None,
              spacing=0.005) -> PrimitiveSet:
    """Two straight edges; the face between them has colour ``inside`` (``inside_b`` on B)."""
    builder = EdgeSceneBuilder(np.asarray(camera), spacing)
    a0, a1, b0, b1 = (np.asarray(v, float) for v in (a0, a1, b0, b1))
    centre = (a0 + a1 + b0 + b1) / 4
    builder.edge(a0, a1, centre, inside)
    builder.edge(b0, b1, centre, inside if inside_b is None else inside_b)
    return builder.build()


def by_type(hyps, ega):
    o = hyps.oppositions
    return o.take(o.ega == ega)


PAPER = EgaParams(parents="middle", encompass_tilts=())  # the paper's construction


def test_box_top_from_above_gives_vertical_ega1_across_the_parents():
    prims = box_top(size=(0.05, 0.05), height=0.1)
    hyps = generate(prims, ega_params=PAPER)
    ega1 = by_type(hyps, 1)
    assert len(ega1) == 2  # the two pairs of opposite edges
    parents = parent_primitives(prims)
    for k in range(len(ega1)):
        T = ega1.tcp[k]
        np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)  # Z_TCP straight down
        i, j = ega1.parents[k]
        assert {i, j} <= set(parents.tolist())
        Xi, Xj = prims.position[i], prims.position[j]
        D = (Xj - Xi) / np.linalg.norm(Xj - Xi)
        np.testing.assert_allclose(T[:3, 0], D, atol=1e-9)  # X_TCP along the parents' line
        np.testing.assert_allclose(T[:3, 3], (Xi + Xj) / 2, atol=1e-12)  # P_TCP = P_p
        d_p = np.linalg.norm(Xj - Xi)
        assert d_p < ega1.aperture[k] <= EgaParams().max_aperture
        assert ega1.sense[k] == CLOSE


def test_tilted_ega1_lean_about_the_closing_axis_and_keep_the_pads_on_the_edges():
    prims = box_top(size=(0.05, 0.05), height=0.1)
    tilt = np.radians(20.0)
    upright = by_type(generate(prims, ega_params=PAPER), 1)
    leaned = by_type(generate(prims, ega_params=replace(PAPER, encompass_tilts=(tilt, -tilt))),
                     1)
    assert len(leaned) == 3 * len(upright)
    for T in leaned.tcp:
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
        assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
        same = [k for k in range(len(upright))
                if np.allclose(upright.tcp[k][:3, 0], T[:3, 0], atol=1e-9)]
        assert len(same) == 1  # the same closing axis and centre as one upright EGA 1
        np.testing.assert_allclose(T[:3, 3], upright.tcp[same[0]][:3, 3], atol=1e-12)
        angle = np.arccos(np.clip(-T[2, 2], -1, 1))
        assert angle == pytest.approx(0.0, abs=1e-9) or angle == pytest.approx(tilt)


def test_lifted_ega1_draw_the_tcp_back_along_its_own_approach_by_a_fraction_of_the_depth():
    prims = box_top(size=(0.05, 0.05), height=0.1)
    tilt, depth = np.radians(20.0), 0.02
    base = replace(PAPER, encompass_tilts=(tilt,), encompass_lifts=(), grasp_depth=depth)
    deep = by_type(generate(prims, ega_params=base), 1)
    lifted = by_type(generate(prims, ega_params=replace(base, encompass_lifts=(0.3, 0.6))), 1)
    assert len(lifted) == 3 * len(deep)
    np.testing.assert_array_equal(lifted.tcp[:len(deep)], deep.tcp)  # the deep ones first
    for k, fraction in ((1, 0.3), (2, 0.6)):
        part = lifted.take(np.arange(k * len(deep), (k + 1) * len(deep)))
        np.testing.assert_allclose(part.tcp[:, :3, :3], deep.tcp[:, :3, :3], atol=1e-12)
        back = np.einsum("nij,nj->ni", deep.tcp[:, :3, :3].transpose(0, 2, 1),
                         part.position - deep.position)
        np.testing.assert_allclose(back, [[0.0, 0.0, -fraction * depth]] * len(deep),
                                   atol=1e-12)  # along −Z_TCP only, tilted ones too
        np.testing.assert_array_equal(part.aperture, deep.aperture)
    # without a hand (no grasp depth) nothing is lifted, and the fractions are checked
    no_hand = replace(base, encompass_lifts=(0.3,), grasp_depth=0.0)
    assert len(by_type(generate(prims, ega_params=no_hand), 1)) == len(
        deep)
    with pytest.raises(ValueError, match="fractions of the grasp depth"):
        EgaParams(encompass_lifts=(1.0,))


def test_params_for_a_hand_take_its_capabilities():
    from ega.specs import GraspCapabilities

    caps = GraspCapabilities(ega_types=frozenset({1, 3}), max_aperture=0.05,
                             pinch_aperture=0.02, grasp_depth=0.015, approach_distance=0.1)
    p = EgaParams.for_hand(caps, parents="middle")
    assert (p.max_aperture, p.pinch_aperture, p.grasp_depth, p.ega_types, p.parents) == (
        0.05, 0.02, 0.015, frozenset({1, 3}), "middle")


def test_box_top_gives_ega3_and_ega4_on_each_parent():
    prims = box_top(size=(0.05, 0.05), height=0.1)
    hyps = generate(prims, ega_params=PAPER)
    for ega in (3, 4):
        grasps = by_type(hyps, ega)
        assert len(grasps) == 4  # two per similar pair, one on each parent
        for k in range(len(grasps)):
            here, there = grasps.parents[k]
            T = grasps.tcp[k]
            np.testing.assert_allclose(T[:3, 3], prims.position[here], atol=1e-12)
            # Y_TCP along the parent's edge (projected on the plane: here horizontal)
            assert abs(abs(T[:3, 1] @ prims.direction[here]) - 1) < 1e-9
            towards = prims.position[there] - prims.position[here]
            if ega == 3:
                np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)
                assert T[:3, 0] @ towards > 0
            else:
                np.testing.assert_allclose(np.abs(T[:3, 0]), [0, 0, 1], atol=1e-9)  # X = n_p
                assert T[:3, 2] @ towards > 0  # approaching the edge from outside
            assert grasps.aperture[k] == EgaParams().pinch_aperture


def test_ega2_is_closed_and_opens():
    hyps = generate(box_top(), ega_params=PAPER)
    ega2 = by_type(hyps, 2)
    assert len(ega2) == 2
    assert np.all(ega2.aperture == 0) and np.all(ega2.sense == OPEN)


def test_pair_breaking_constraint_3_gives_no_ega1_or_ega2():
    # two facing edges whose middles are offset along them: |Θ·D| = 0.6 > C = 0.3
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0.02, 0.04, 0.1), (0.10, 0.04, 0.1))
    hyps = generate(prims, ega_params=PAPER)
    assert hyps.counts["similar_pairs"] == 1
    assert set(hyps.oppositions.ega.tolist()) == {3, 4}


def test_constraint_3_threshold_is_the_parameter_c():
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0.02, 0.04, 0.1), (0.10, 0.04, 0.1))
    hyps = generate(prims, ega_params=replace(PAPER, orthogonality_max=0.65))
    assert {1, 2} <= set(hyps.oppositions.ega.tolist())


def test_facing_parents_sit_in_the_middle_of_the_overlap():
    # the same offset edges: they face each other for x in [0.02, 0.06]
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0.02, 0.04, 0.1), (0.10, 0.04, 0.1))
    hyps = generate(prims, ega_params=ONE_FACING)
    ega1 = by_type(hyps, 1)
    assert len(ega1) == 1
    i, j = ega1.parents[0]
    Xi, Xj = prims.position[i], prims.position[j]
    assert 0.03 <= Xi[0] <= 0.05 and abs(Xi[0] - Xj[0]) < 0.005  # opposite, mid-overlap
    np.testing.assert_allclose(ega1.tcp[0][:3, 3], (Xi + Xj) / 2, atol=1e-12)
    assert abs(ega1.tcp[0][:3, 0] @ [1.0, 0, 0]) < 0.15  # X_TCP across the edges


ONE_FACING = EgaParams(parents_per_pair=1, encompass_tilts=())


def test_facing_and_middle_parents_agree_on_equal_edges():
    prims = box_top(size=(0.05, 0.05), height=0.1)
    facing = by_type(generate(prims, ega_params=ONE_FACING), 1)
    middle = by_type(generate(prims, ega_params=PAPER), 1)
    assert len(facing) == len(middle) == 2
    np.testing.assert_allclose(np.sort(facing.position, axis=0),
                               np.sort(middle.position, axis=0), atol=0.004)


def test_more_parents_per_pair_spread_along_the_stretch():
    # a 10 cm box top: three places along each long pair, 15 mm apart at least
    prims = box_top(size=(0.10, 0.05), height=0.1)
    ega1 = by_type(generate(prims, ega_params=EgaParams(parents_per_pair=3, encompass_tilts=())), 1)
    across = ega1.take(np.flatnonzero(ega1.parent_distance < 0.06))  # across the 5 cm
    assert len(across) == 3
    x = np.sort(across.position[:, 0])
    assert np.all(np.diff(x) >= 0.015) and abs(np.median(x) - prims.position[:, 0].mean()) < 0.006
    for k in range(len(across)):  # each pair still faces across: X_TCP ⟂ the long edges
        assert abs(across.tcp[k][:3, 0] @ [1.0, 0, 0]) < 0.15
    # a spacing larger than the stretch leaves the middle one only
    one = by_type(generate(prims, ega_params=EgaParams(parents_per_pair=3, parent_spacing=0.2,
                                                         encompass_tilts=())), 1)
    assert len(one.take(np.flatnonzero(one.parent_distance < 0.06))) == 1


def test_unknown_parent_choice_lists_the_valid_ones():
    with pytest.raises(KeyError, match="unknown parent choice 'edge'; valid: facing, middle"):
        EgaParams(parents="edge")


def test_non_coplanar_pair_gives_nothing():
    # skew edges: one along x at z = 0.1, the other along z-ish, 4 cm away
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0.03, 0.04, 0.07), (0.03, 0.06, 0.13))
    value, ok = cop(prims, np.array([3]), np.array([prims.contours[1][3]]))
    assert ok[0] and abs(value[0]) < np.cos(np.radians(10))
    hyps = generate(prims)
    assert hyps.counts["similar_pairs"] == 0
    assert len(hyps.oppositions) == 0


def test_different_colours_facing_each_other_give_nothing():
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0, 0.04, 0.1), (0.06, 0.04, 0.1),
                      inside=RED, inside_b=BLUE)
    i, j = prims.contours[0][5], prims.contours[1][5]
    assert coc(prims, np.array([i]), np.array([j]))[0] < RelationParams().cocolour_min
    hyps = generate(prims)
    assert hyps.counts["similar_pairs"] == 0 and len(hyps.oppositions) == 0


def test_same_colours_facing_each_other_are_similar():
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0, 0.04, 0.1), (0.06, 0.04, 0.1))
    hyps = generate(prims)
    assert hyps.counts["similar_pairs"] == 1
    assert hyps.relations.associations[hyps.relations.similar][0] >= 3


ORANGE_LIT, ORANGE_SHADED = (0.9, 0.47, 0.09), (0.45, 0.24, 0.045)


def test_the_lit_and_the_shaded_side_of_one_curved_object_are_alike_only_with_shading():
    # a lying bar's two silhouettes: the same orange, one side in light, one in shade
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0, 0.03, 0.1), (0.06, 0.03, 0.1),
                      inside=ORANGE_LIT, inside_b=ORANGE_SHADED)
    paper = generate(prims, relation_params=RelationParams(colour_model="rgb"))
    shading = generate(prims)  # the default
    assert paper.counts["similar_pairs"] == 0
    assert shading.counts["similar_pairs"] == 1 and len(by_type(shading, 1)) > 0


@pytest.mark.parametrize(("a", "b", "alike"), [
    (ORANGE_LIT, ORANGE_SHADED, True),     # same hue, half the light
    (RED, BLUE, False), (GREY, ORANGE_LIT, False),
    ((0.29, 0.30, 0.55), GREY, False),     # a blue-grey is not a grey
    ((0.8, 0.8, 0.8), (0.1, 0.1, 0.1), False),  # white vs black: too different in brightness
    ((0.02, 0.03, 0.02), (0.04, 0.02, 0.03), True),  # both dark: RGB decides
])
def test_shading_colour_distance(a, b, alike):
    from ega.geometry.relations import colour_distance

    d = float(colour_distance(np.array(a), np.array(b), "shading"))
    assert 0.0 <= d <= 1.0
    assert (d <= 1 - RelationParams().cocolour_min) is alike, d
    assert colour_distance(np.array(a), np.array(b), "rgb") == pytest.approx(
        np.linalg.norm(np.subtract(a, b)) / np.sqrt(3))  # the paper's


def test_unknown_colour_model_is_refused():
    from ega.geometry.relations import colour_distance

    with pytest.raises(ValueError, match="rgb"):
        colour_distance(np.zeros(3), np.ones(3), "hsv")


@pytest.mark.parametrize("camera", [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (0.5, 0.2, 0.3)])
def test_chosen_normal_faces_the_camera(camera):
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0, 0.04, 0.1), (0.06, 0.04, 0.1),
                      camera=camera)
    parents = parent_primitives(prims)
    planes = common_planes(prims, parents[:1], parents[1:])
    assert len(planes) == 1
    n = planes.normal[0]
    assert n @ (planes.point[0] - np.asarray(camera)) < 0
    np.testing.assert_allclose(np.abs(n), [0, 0, 1], atol=1e-9)


def test_cop_matches_the_formula_and_is_axial():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(2, 3))
    T = rng.normal(size=(2, 3))
    prims = PrimitiveSet.from_arrays(X, T, [[0], [1]], camera_position=[0, 0, 2])
    v = X[1] - X[0]
    t = T / np.linalg.norm(T, axis=1, keepdims=True)
    ni = np.cross(t[0], v) / np.linalg.norm(np.cross(t[0], v))
    nj = np.cross(t[1], v) / np.linalg.norm(np.cross(t[1], v))
    value, ok = cop(prims, np.array([0]), np.array([1]))
    assert ok[0] and value[0] == pytest.approx(nj @ ni)
    flipped = PrimitiveSet.from_arrays(X, T * [[1], [-1]], [[0], [1]], camera_position=[0, 0, 2])
    assert abs(cop(flipped, np.array([0]), np.array([1]))[0][0]) == pytest.approx(abs(value[0]))


def test_degenerate_pair_carries_no_plane():
    X = np.array([[0, 0, 0], [0.1, 0, 0]], float)
    T = np.array([[1, 0, 0], [0, 1, 0]], float)  # Θ_0 ∥ V
    prims = PrimitiveSet.from_arrays(X, T, [[0], [1]], camera_position=[0, 0, 1])
    value, ok = cop(prims, np.array([0]), np.array([1]))
    assert not ok[0] and value[0] == 0


def test_coc_uses_the_facing_sides():
    # primitive 0 at y = 0 and 1 at y = 0.04, both along +x, camera above
    X = np.array([[0, 0, 0.1], [0, 0.04, 0.1]], float)
    T = np.array([[1, 0, 0], [1, 0, 0]], float)
    # s = (C − X) × Θ with C above: for Θ = +x, s points to +y (left of the walk as seen)
    left = np.array([RED, BLUE])  # 0's +y side red (faces 1); 1's +y side blue (away from 0)
    right = np.array([GREY, RED])  # 1's −y side red (faces 0)
    prims = PrimitiveSet.from_arrays(X, T, [[0], [1]], [0, 0, 1], left, right)
    np.testing.assert_allclose(prims.side_normals()[0], [0, 1, 0], atol=1e-12)
    assert coc(prims, np.array([0]), np.array([1]))[0] == pytest.approx(1.0)
    swapped = PrimitiveSet.from_arrays(X, T, [[0], [1]], [0, 0, 1], right, left)
    assert coc(swapped, np.array([0]), np.array([1]))[0] < 0.7


def test_aperture_limits_ega1_and_ega2():
    wide = box_top(size=(0.08, 0.08))  # d_p = 0.08 > d_max = 0.068
    hyps = generate(wide)
    assert not ({1, 2} & set(hyps.oppositions.ega.tolist()))
    hyps = generate(wide, ega_params=replace(PAPER, max_aperture=0.1))
    ega1 = by_type(hyps, 1)
    assert len(ega1) == 2
    np.testing.assert_allclose(ega1.aperture, 0.1)  # min(d_p + clearance, d_max)


def test_only_requested_types_are_made():
    hyps = generate(box_top(), ega_params=EgaParams(ega_types=frozenset({1, 3})))
    assert set(hyps.oppositions.ega.tolist()) == {1, 3}


def test_contour_relation_needs_three_associations():
    # long facing edges that overlap by a single primitive's width: too few associations
    prims = two_edges((0, 0, 0.1), (0.05, 0, 0.1), (0.045, 0.04, 0.1), (0.095, 0.04, 0.1))
    rel = contour_relations(prims, RelationParams())
    assert 0 < rel.associations.max() < 3 and rel.similar.sum() == 0
    # full overlap: plenty
    prims = two_edges((0, 0, 0.1), (0.05, 0, 0.1), (0, 0.04, 0.1), (0.05, 0.04, 0.1))
    rel = contour_relations(prims, RelationParams())
    assert rel.associations.max() == 20 and rel.similar.sum() == 1


def test_short_contours_need_two_associations_per_primitive():
    # single-primitive contours facing each other: a→b and b→a are all there can be
    X = np.array([[0, 0, 0.1], [0, 0.04, 0.1]], float)
    T = np.array([[1, 0, 0], [1, 0, 0]], float)
    colours = np.array([RED, RED])
    prims = PrimitiveSet.from_arrays(X, T, [[0], [1]], [0, 0, 1], colours, colours)
    rel = contour_relations(prims, RelationParams())
    assert rel.associations.tolist() == [2] and rel.similar.tolist() == [True]
    hyps = generate(prims)
    assert {1, 2, 3, 4} == set(hyps.oppositions.ega.tolist())
    # 2-primitive contours give at most 4; min_associations = 5 then asks for all 4
    prims = two_edges((0, 0, 0.1), (0.01, 0, 0.1), (0, 0.04, 0.1), (0.01, 0.04, 0.1))
    assert contour_relations(prims, RelationParams(min_associations=5)).similar.sum() == 1


@pytest.mark.parametrize(("gap", "min_clearance", "expected"), [
    (0.066, 0.006, 0),  # 1 mm per side: the fingers would land on the edges
    (0.066, 0.0, 1),  # the paper's d_p < d_max
    (0.060, 0.006, 1),  # 4 mm per side
])
def test_ega1_needs_room_beside_both_edges(gap, min_clearance, expected):
    prims = two_edges((0, 0, 0.1), (0.06, 0, 0.1), (0, gap, 0.1), (0.06, gap, 0.1))
    params = replace(ONE_FACING, encompass_min_clearance=min_clearance)
    ega1 = by_type(generate(prims, ega_params=params), 1)
    assert len(ega1) == expected
    assert np.all(ega1.aperture <= params.max_aperture)
