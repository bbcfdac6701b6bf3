"""The depths the stereo matcher searches: the workspace's when the capture gives one, the full
range where it does not."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ega.vision_backends.stereo.dense import disparity_range, full_depth_range
from ega.vision_backends.stereo.params import StereoParams, parse_options
from ega.vision_backends.stereo.pipeline import search_depths, with_search_depths
from ega.vision_backends.stereo.rectify import make_rectification

from .synthetic import BASELINE, F, W, rig


@pytest.fixture(scope="module")
def rect():
    return make_rectification(rig())  # left camera at the origin looking along +z


def test_without_a_workspace_the_full_range_is_searched(rect):
    near, far = search_depths(rect, None, W)
    assert near == pytest.approx(F * BASELINE / (W / 2)) and far == math.inf


def test_the_workspace_sets_the_depths_it_spans_in_view(rect):
    box = np.array([[-0.1, -0.1, 0.8], [0.1, 0.1, 1.1]])  # in front of the camera
    near, far = search_depths(rect, box, W, margin=0.05)
    assert near == pytest.approx(0.75, abs=1e-6) and far == pytest.approx(1.15, abs=1e-6)
    # a box reaching far to the side: only the part the image sees counts
    wide = np.array([[-3.0, -0.1, 0.8], [0.1, 0.1, 1.1]])
    assert search_depths(rect, wide, W, margin=0.0)[0] > 0.79
    behind = np.array([[-0.1, -0.1, -1.0], [0.1, 0.1, -0.5]])
    assert search_depths(rect, behind, W)[1] == math.inf  # out of view: the full range


def test_open_ranges_are_resolved_and_explicit_ones_kept(rect):
    box = np.array([[-0.1, -0.1, 0.8], [0.1, 0.1, 1.1]])
    p = with_search_depths(StereoParams(), rect, box, W, rig_depths=(0.4, 2.0))
    assert p.match.z_range == pytest.approx((0.75, 1.15))
    assert p.dense.z_range == (0.4, 2.0)  # the rig's depths, not the workspace's (docs/stereo.md)
    wide = with_search_depths(StereoParams(), rect, box, W, rig_depths=(0.9, 2.0))
    assert wide.match.z_range == pytest.approx((0.9, 1.15))  # the workspace within the rig's
    apart = with_search_depths(StereoParams(), rect, box, W, rig_depths=(2.0, 3.0))
    assert apart.match.z_range == pytest.approx((0.75, 1.15))  # disjoint: the workspace's
    alone = with_search_depths(StereoParams(), rect, None, W, rig_depths=(0.5, 3.0))
    assert alone.match.z_range == (0.5, 3.0) and alone.dense.z_range == (0.5, 3.0)
    q = parse_options(StereoParams(), {"match.z_range": "0.3,2", "dense.z_range": "0.5,3"})
    q = with_search_depths(q, rect, box, W, rig_depths=(0.4, 2.0))
    assert q.match.z_range == (0.3, 2.0) and q.dense.z_range == (0.5, 3.0)


def test_a_pair_that_says_nothing_of_its_depths_is_searched_over_the_full_range(rect):
    """A pair given as images with a plain OpenCV calibration (``ega perceive --left/--right``):
    the dense matcher must not search only a table's depths, or every disparity of a scene
    farther away is wrong (a real pair 2–5 m away gave 743 primitives instead of 1,426)."""
    p = with_search_depths(StereoParams(), rect, None, W)
    full = full_depth_range(rect.focal, rect.baseline, W)
    assert p.match.z_range == full and p.dense.z_range == full
    d_min, n = disparity_range(rect.focal, rect.baseline, p.dense.z_range)
    assert d_min == 0 and d_min + n >= W / 2
