"""The rx60 with the stereo backend: its tool is checked opened as preshaped, and a short
``ega run`` on the default scene makes grasp attempts (it made none before the rig, the
uncertainty-aware co-planarity and ``kinematics_at`` were in place)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from ega.embodiments.rx60_parallel.robot import Rx60Parallel
from ega.embodiments.rx60_parallel.sim import RIG_LOOK_AT, RIG_POSITION, simulation_interface
from ega.robot.collision import CollisionWorld


@pytest.fixture(scope="module")
def robot() -> Rx60Parallel:
    return Rx60Parallel()


def test_kinematics_at_opens_the_jaws(robot: Rx60Parallel) -> None:
    T = robot.kinematics.fk(robot.home)
    centre, x = T[:3, 3], T[:3, 0]

    def hit(aperture: float, point: np.ndarray) -> bool:
        world = CollisionWorld(robot.kinematics_at(aperture), [], point[None], 0.01, None)
        return world.tool_in_collision(robot.home)

    assert hit(0.0, centre) and not hit(0.03, centre)  # an edge between open pinch fingers
    assert hit(0.068, centre + 0.034 * x) and not hit(0.068, centre + 0.012 * x)
    assert robot.kinematics_at(0.0301) is robot.kinematics_at(0.03)  # cached per mm
    np.testing.assert_allclose(robot.kinematics_at(0.05).fk(robot.home), T, atol=1e-9)


def test_rig_sees_the_whole_region_of_interest(robot: Rx60Parallel) -> None:
    rig = simulation_interface(robot).rig
    assert rig is not None and rig.position == RIG_POSITION and rig.look_at == RIG_LOOK_AT
    calib = rig.calibration()
    lo, hi = robot.workspace
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], 0.15)])
    uv = calib.left.project(corners)
    assert np.all(uv[:, 0] > 0) and np.all(uv[:, 0] < rig.width)
    assert np.all(uv[:, 1] > 0) and np.all(uv[:, 1] < rig.height)


def test_short_stereo_run_on_default_makes_an_attempt(tmp_path) -> None:
    from ega.behaviour.exploration import Exploration, RunConfig
    from ega.behaviour.memory import EpisodicMemory

    t0 = time.perf_counter()
    summary = Exploration(RunConfig(embodiment="rx60_parallel", backend="stereo",
                                    scene="default", attempts=1, seed=0,
                                    memory=str(tmp_path / "m.db"))).run()
    assert summary.attempts == 1
    assert time.perf_counter() - t0 < 30.0
    with EpisodicMemory(tmp_path / "m.db") as memory:
        counts, filters, prims = memory.db.execute(
            "SELECT counts, filter_counts, primitives FROM captures").fetchone()
    assert json.loads(filters)["accepted"] >= 1 and json.loads(counts)["similar_pairs"] >= 5
    first = json.loads(prims)["primitives"][0]
    assert first["direction_sigma"] > 0 and first["position_sigma"] > 0
