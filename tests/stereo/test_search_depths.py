"""The depths the stereo matcher searches: the workspace's when the capture gives one, the full
range where it does not."""

from __future__ import annotations

import math

import numpy as np
import pytest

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
    p = with_search_depths(StereoParams(), rect, box, W)
    assert p.match.z_range == pytest.approx((0.75, 1.15))
    assert p.dense.z_range == (0.4, 2.0)  # fixed by default (docs/stereo.md)
    q = parse_options(StereoParams(), {"match.z_range": "0.3,2", "dense.z_range": "none"})
    q = with_search_depths(q, rect, box, W)
    assert q.match.z_range == (0.3, 2.0) and q.dense.z_range == (0.3, 2.0)
