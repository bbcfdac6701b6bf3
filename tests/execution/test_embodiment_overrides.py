"""Per-embodiment overrides the executor honours (F/T thresholds), and the too-heavy object."""

from __future__ import annotations

import dataclasses

from ega.embodiments.rx60_parallel import params as P
from ega.execution import (
    DEFAULT_THRESHOLDS,
    CollisionThresholds,
    ExecutionConfig,
    GraspExecutor,
    Outcome,
    Truth,
    top_grasp,
)
from ega.sim import library


def test_the_executor_takes_the_embodiments_thresholds_unless_told_otherwise(world_with):
    _, robot = world_with()
    assert GraspExecutor(robot).thresholds == DEFAULT_THRESHOLDS  # the rx60 gives none
    own = CollisionThresholds(force=4.0, torque=0.3)
    robot.interface = dataclasses.replace(robot.interface, ft_thresholds=own)
    ex = GraspExecutor(robot)
    assert ex.thresholds == own and ex.monitor.thresholds == own
    assert ex.config.thresholds == own
    given = CollisionThresholds(force=20.0)
    assert GraspExecutor(robot, ExecutionConfig(thresholds=given)).thresholds == given


def test_heavy_is_beyond_what_the_pg70s_friction_can_hold():
    capacity = 2 * P.GRIP_FORCE * max(P.PAD_FRICTION, library.get("heavy").friction)  # [N]
    assert library.get("heavy").mass * 9.81 > 1.3 * capacity


def test_a_full_grip_on_the_heavy_box_does_not_lift_it(rx60, world_with):
    world, robot = world_with("heavy")
    g = top_grasp(world.objects[0], rx60.capabilities)
    res = GraspExecutor(robot).execute(g.tcp, g.aperture)
    assert res.label is not Outcome.SUCCESSFUL, res.reason
    assert res.ground_truth.truth is not Truth.HELD
