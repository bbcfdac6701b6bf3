"""The antipodal point-pair baseline: valid right-handed grasps, in the same harness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ega.grasping.antipodal import NOT_EGA, AntipodalParams, PointCloud, antipodal_grasps


def box_cloud(size=(0.04, 0.06, 0.04), centre=(0.45, 0.0, 0.02), step=0.004) -> PointCloud:
    """Points and outward normals on the five visible faces of a box (no bottom) [m]."""
    h = np.asarray(size) / 2
    c = np.asarray(centre)
    pts, nrm = [], []
    for axis in range(3):
        for sign in (-1, 1):
            if axis == 2 and sign < 0:
                continue
            others = [a for a in range(3) if a != axis]
            g = [np.arange(-h[a], h[a] + 1e-9, step) for a in others]
            uu, vv = np.meshgrid(*g)
            p = np.zeros((uu.size, 3))
            p[:, others[0]], p[:, others[1]] = uu.ravel(), vv.ravel()
            p[:, axis] = sign * h[axis]
            n = np.zeros_like(p)
            n[:, axis] = sign
            pts.append(p + c)
            nrm.append(n)
    return PointCloud(np.concatenate(pts), np.concatenate(nrm))


def test_grasps_are_right_handed_antipodal_and_fit_the_hand():
    cloud = box_cloud()
    params = AntipodalParams()
    g, pairs = antipodal_grasps(cloud, 0.068, params, np.random.default_rng(0))
    assert pairs > 0 and 0 < len(g) <= params.max_grasps
    R = g.tcp[:, :3, :3]
    assert np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(np.cross(R[:, :, 2], R[:, :, 0]), R[:, :, 1])  # Y = Z × X
    assert np.allclose(g.tcp[:, 3], [0, 0, 0, 1])
    # the 40 mm sides are graspable, the 60 mm side too (< 68 mm − 2·2 mm); never wider
    assert np.all(g.parent_distance <= 0.068 - 2 * params.min_clearance + 1e-9)
    assert np.all((g.aperture > g.parent_distance) & (g.aperture <= 0.068))
    # X along a face normal of the box: a pair of opposite faces
    x = np.abs(R[:, :, 0])
    assert np.all(x.max(axis=1) > math.cos(params.friction_angle))
    # approach from above-ish: Z never points up
    assert np.all(R[:, 2, 2] < 0.1)
    assert np.all(g.sense == 1)


def test_no_pair_without_opposite_normals():
    cloud = box_cloud()
    top = cloud.normals[:, 2] > 0.5
    g, pairs = antipodal_grasps(PointCloud(cloud.points[top], cloud.normals[top]), 0.068,
                                AntipodalParams(), np.random.default_rng(0))
    assert pairs == 0 and len(g) == 0


@pytest.fixture(scope="module")
def box_world():
    from ega.execution import robot_world
    from ega.plugins.manager import get_plugin_manager
    from ega.sim import load_scene

    emb = get_plugin_manager().embodiments.get("rx60_parallel").factory()
    world, _ = robot_world(emb, load_scene("single:box_small"))
    return emb, world


def test_source_on_a_simulated_capture_gives_non_ega_hand_grasps(box_world):
    from ega.geometry.params import EgaParams
    from ega.grasping.grasp_sources import make_grasp_source

    emb, world = box_world
    source = make_grasp_source("antipodal", emb, EgaParams(), seed=3)
    proposal = source.propose(world.capture(), None)
    g = proposal.grasps
    assert len(g) > 0 and proposal.counts["hypotheses"] == len(g)
    assert proposal.counts["points"] > 0 and proposal.counts["antipodal_pairs"] > 0
    assert np.all(g.ega == NOT_EGA)
    assert np.allclose(np.linalg.det(g.tcp[:, :3, :3]), 1.0)
    lo, hi = np.asarray(emb.workspace)
    assert np.all((g.position >= lo - 1e-9) & (g.position <= hi + 1e-9))
    again = make_grasp_source("antipodal", emb, EgaParams(), seed=3).propose(world.capture(),
                                                                             None)
    assert np.array_equal(again.grasps.tcp, g.tcp)  # seeded


def test_unknown_grasp_source_lists_the_valid_ones():
    from ega.errors import UnknownNameError
    from ega.grasping.grasp_sources import make_grasp_source

    with pytest.raises(UnknownNameError, match="valid: antipodal, ega"):
        make_grasp_source("gpd", None, None)


def test_ega_source_takes_the_parent_choice():
    from ega.errors import EgaError
    from ega.geometry.params import EgaParams
    from ega.grasping.grasp_sources import make_grasp_source

    source = make_grasp_source("ega:middle", None, EgaParams())
    assert source.ega_params.parents == "middle" and source.name == "ega:middle"
    assert make_grasp_source("ega", None, EgaParams()).ega_params.parents == "facing"
    with pytest.raises(EgaError, match="takes options 'facing', 'middle', 'rgb', 'shading', "
                                       "'tilted', 'upright', 'lifted', 'deep', 'rolled', "
                                       "'unrolled'.*got 'edge'"):
        make_grasp_source("ega:edge", None, EgaParams())
    paper = make_grasp_source("ega:middle,rgb,upright,deep,unrolled", None, EgaParams())
    assert paper.ega_params.parents == "middle" and paper.ega_params.encompass_tilts == ()
    assert paper.ega_params.encompass_lifts == () and not paper.ega_params.roll_round
    ours = make_grasp_source("ega", None, EgaParams()).ega_params
    assert len(ours.encompass_tilts) == 4 and len(ours.encompass_lifts) == 2
    assert paper.relation_params.colour_model == "rgb"
    assert make_grasp_source("ega", None, EgaParams()).relation_params.colour_model == "shading"


def test_proposed_ranker_keeps_the_order():
    from ega.plugins.manager import make_ranker

    scores = make_ranker("proposed").score(np.zeros(4), None)
    assert list(np.argsort(-scores, kind="stable")) == [0, 1, 2, 3]
