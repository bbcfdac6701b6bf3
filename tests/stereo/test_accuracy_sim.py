"""Accuracy of the stereo backend against the simulator's true edges, and agreement of its grasp
hypotheses with the oracle's (the measures of ``benchmarks/perception_accuracy.py``).

Thresholds: the values measured on this machine (docs/stereo.md, "Accuracy against ground
truth") with a margin of roughly 1.5–2× on the errors and 10–15 points on the fractions, so that
rendering differences between machines or small parameter changes do not trip them while a real
regression (e.g. a wrong disparity sign, a broken sub-pixel step, lost contours) does.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

sim = pytest.importorskip("ega.sim")
pytest.importorskip("mujoco")

from ega.bench.agreement import (  # noqa: E402
    primitive_agreement,
    stereo_visible,
)
from ega.bench.edge_errors import (  # noqa: E402
    EdgeErrors,
    by_band,
    capture_errors,
    with_rig_distance,
)
from ega.vision_backends.oracle import make_backend  # noqa: E402
from ega.vision_backends.stereo.pipeline import StereoBackend  # noqa: E402
from ega.viz.images import image_orientation  # noqa: E402


def _run(spec: str, factor: float = 1.0):
    # flat colours: these tests measure edges against the true *geometric* edges, and on
    # textured surfaces the grain's own edges (correct 3D points on the faces, see
    # test_disparity.py) would count as errors
    try:
        scene = dataclasses.replace(sim.load_scene(spec), look="flat")
        world = sim.build_world(with_rig_distance(scene, factor))
        capture = world.capture()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"cannot render the simulated scene: {exc}")
    prims = StereoBackend().perceive(capture)
    errors = capture_errors(capture, prims)
    oracle = make_backend().perceive(capture)
    world.close()
    return capture, prims, errors, oracle


@pytest.fixture(scope="module")
def box_runs() -> dict[float, tuple]:
    return {f: _run("single:box_large@1", f) for f in (0.85, 1.0, 1.2)}


@pytest.fixture(scope="module")
def default_run() -> tuple:
    return _run("default")


def test_box_accuracy(box_runs) -> None:
    _, prims, errors, _ = box_runs[1.0]
    stats = by_band(errors).total
    assert stats.count == len(prims) >= 40  # measured 61
    assert stats.median_position < 2.5e-3  # measured 1.4 mm
    assert math.degrees(stats.median_angle) < 6.0  # measured 3.1°
    assert stats.within >= 0.75  # measured 0.90


def test_error_grows_with_distance(box_runs) -> None:
    """Stereo depth error grows with the square of the distance: the same box seen from 0.85×
    and 1.2× the usual distance (measured medians 0.6 and 2.2 mm)."""
    near, far = (by_band(box_runs[f][2]).total for f in (0.85, 1.2))
    assert near.median_position < 1.5e-3 and far.median_position < 4e-3
    assert near.median_position < far.median_position
    table = by_band(EdgeErrors.concatenate([r[2] for r in box_runs.values()]))
    low, _, high = table.bands
    assert low.count >= 20 and high.count >= 20
    assert low.median_position < high.median_position


def test_default_scene_accuracy(default_run) -> None:
    _, prims, errors, _ = default_run
    stats = by_band(errors).total
    assert stats.count == len(prims) >= 100  # measured 141
    assert stats.median_position < 4.5e-3  # measured 2.8 mm (cup / can / bowl silhouettes)
    assert math.degrees(stats.median_angle) < 18.0  # measured 12°
    assert stats.within >= 0.6  # measured 0.74


def test_hypotheses_agree_with_the_oracle(default_run) -> None:
    """Most of the stereo top-20 exist among the oracle's hypotheses (measured 15 of 20); the
    reverse is low by nature (measured 2 of 20): the oracle's best-ranked grasps are top-down
    ones on horizontal rims and box tops, which edge stereo barely reconstructs.

    The oracle has about 80 top-down grasps here, all with R_S = 1 up to rounding: its top 20
    are the first 20 of them in generation order (ties,
    :data:`ega.grasping.rankers.SCORE_RESOLUTION`),
    the same with every MuJoCo version. Ranked on the raw scores, the 1e-15 residues of the
    settled poses' tilts chose them instead: 3 of 20 matched with MuJoCo 4.0.1, 0 with 4.1.0.

    With the default facing parents (three per pair) the stereo top 20 agree more (18 of 20)
    and the reverse is 0 of 20: the oracle's first 20 ties are then three places on each of
    fewer pairs. The reverse is checked on the paper's parents, one per pair."""
    from ega.geometry.params import EgaParams

    _, prims, _, oracle = default_run
    ag = primitive_agreement(prims, oracle)
    assert ag.count_a >= 10 and ag.count_b > 100
    assert ag.a_in_b >= 0.4
    paper = primitive_agreement(prims, oracle, ega_params=EgaParams(parents="middle"))
    assert paper.a_in_b >= 0.4 and paper.b_in_a >= 0.05


def test_stereo_visible_oracle(default_run) -> None:
    capture, _, _, oracle = default_run
    seen = stereo_visible(oracle, capture)
    assert 0 < len(seen) < len(oracle)
    theta = image_orientation(seen, capture)
    assert np.all(np.abs(np.sin(theta)) >= math.sin(math.radians(12.0)) - 1e-9)
    assert all(len(c) >= 3 for c in seen.contours) and seen.contour_count > 10
