"""The executor: the paper's outcomes against ground truth, and nothing physical raises."""

from __future__ import annotations

import dataclasses
import json
import math

import mujoco
import numpy as np
import pytest

from ega.execution import GraspExecutor, Outcome, Truth, top_grasp
from ega.execution.known_grasps import rim_grasp
from ega.execution.robot import SimRobot


def _turned(T: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = T.copy()
    out[:3, :3] = T[:3, :3] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return out


def test_box_is_grasped_carried_and_dropped_within_speed_limits(rx60, world_with):
    world, robot = world_with("box_small", yaw=0.4)
    g = top_grasp(world.objects[0], rx60.capabilities)
    ex = GraspExecutor(robot)
    res = ex.execute(g.tcp, g.aperture)
    assert res.label is Outcome.SUCCESSFUL, res.reason
    gt = res.ground_truth
    assert gt.truth is Truth.HELD and gt.lifted_object == "box_small" and gt.in_drop_zone
    assert gt.lift_height > 0.08 and gt.moved_objects == ["box_small"]
    assert abs(res.apertures["closed"] - g.width) < 0.003
    assert list(res.timings) == ["to_approach", "approach", "close", "lift", "hold", "carry",
                                 "lower", "release", "home"]
    assert res.speed_ratio <= ex.config.motion.speed_fraction * 1.15
    assert np.abs(robot.q - rx60.home).max() < 0.02
    json.dumps(res.to_dict(), allow_nan=False)


def test_the_carry_crosses_above_the_drop_pose(rx60, world_with):
    world, robot = world_with("box_small")
    ex = GraspExecutor(robot)
    goal = robot.interface.drop_tcp
    start = top_grasp(world.objects[0], rx60.capabilities).tcp.copy()
    start[2, 3] += ex.config.lift_height  # where a lifted box is
    q0 = ex.kin.ik(start, seed=rx60.home).q
    across, down = ex._over_the_top(q0, goal, ex._rises(q0, ex.kin.fk(q0), goal, None))
    path = np.vstack([across, down[1:]])
    np.testing.assert_allclose(down[0], across[-1])  # the lowering starts where it crossed
    z = np.array([ex.kin.fk(q)[2, 3] for q in path])
    top = goal[2, 3] + ex.config.carry_rise
    assert z.max() >= top - 1e-3 and z[0] < top - 0.05  # up from the lift, over at the top
    assert abs(ex.kin.fk(across[-1])[2, 3] - top) < 1e-3  # lowered from the top to the goal
    np.testing.assert_allclose(ex.kin.fk(path[-1])[:3, 3], goal[:3, 3], atol=1e-3)
    assert np.all(np.abs(np.diff(path, axis=0)).max(axis=1) <= ex.config.motion.max_joint_jump)


def test_the_crossing_clears_the_highest_seen_point_by_what_hangs_below_the_hand():
    from ega.execution.executor import crossing_height, crossing_stops
    from ega.robot.collision import SurfaceBox, support_height

    table = SurfaceBox((0.5, 0.0, 0.425), (0.8, 1.2, 0.85))  # top at 0.85 m
    assert support_height([table], (0.5, 0.2, 0.97)) == pytest.approx(0.85)
    assert support_height([table], (1.5, 0.2, 0.97)) == -np.inf  # beside the table
    assert support_height([table], (0.5, 0.2, 0.80)) == -np.inf  # under its top
    rng = np.random.default_rng(0)
    seen = np.column_stack([rng.uniform(0.3, 0.7, 2000), rng.uniform(-0.4, 0.4, 2000),
                            rng.uniform(0.85, 0.98, 2000)])
    seen[0, 2] = 1.60  # one stray point does not send the arm up
    tcp = np.eye(4)
    tcp[2, 3] = 0.97  # a rim 12 cm above the table: the pot hangs at most 12 cm
    z = crossing_height(tcp, seen, 0.85, clearance=0.03)
    assert z == pytest.approx(0.98 + 0.12 + 0.03, abs=2e-3)
    assert crossing_height(tcp, np.zeros((0, 3)), 0.85) is None
    rise = 1.0 + 0.01 * np.arange(11)  # a rise of 10 cm in 1 cm waypoints
    assert crossing_stops(rise) == [10, 7, 4, 1, 0]
    assert crossing_stops(1.0 + 0.01 * np.arange(101)) == [100, 97, 94, 91, 88, 85, 82, 0]
    assert crossing_stops(np.array([1.0])) == [0]  # it could not rise at all


def test_the_carry_crosses_as_high_as_the_scene_needs_and_the_arm_can(rx60, world_with):
    world, robot = world_with("box_small")
    ex = GraspExecutor(robot)
    goal = robot.interface.drop_tcp
    start = top_grasp(world.objects[0], rx60.capabilities).tcp.copy()
    start[2, 3] += ex.config.lift_height
    q0 = ex.kin.ik(start, seed=rx60.home).q
    here = ex.kin.fk(q0)
    for wanted in (goal[2, 3] + 0.2, 5.0):  # reachable, and far above the arm's reach
        legs = ex._over_the_top(q0, goal, ex._rises(q0, here, goal, wanted))
        assert legs is not None
        z = np.array([ex.kin.fk(q)[2, 3] for q in legs[0]])
        np.testing.assert_allclose(ex.kin.fk(legs[1][-1])[:3, 3], goal[:3, 3], atol=1e-3)
        if wanted < 5.0:
            assert abs(z.max() - wanted) < 1e-3
        else:  # as high as the arm gets (below 1 m), well above the plain crossing
            assert goal[2, 3] + ex.config.carry_rise + 0.05 < z.max() < 1.0


def test_setting_down_on_the_heap_in_the_drop_zone_is_not_a_collision(rx60):
    from ega.execution.robot import robot_world
    from ega.sim import library
    from ega.sim.scene import Placement, Scene

    # a box already lies where the drop pose lowers the next one: it lands on it
    drop = rx60.simulation().drop_tcp[:3, 3]

    def scene(dx: float) -> Scene:
        return Scene("heap", 0, (
            Placement(library.get("box_small"), (0.45, 0.0, 0.0), (0.0, 0.0, 0.0)),
            Placement(library.get("box_large"), (drop[0] + dx, drop[1], 0.0), (0, 0, 0))))

    world, robot = robot_world(rx60, scene(0.0), use_rig=False)
    shift = world.objects[0].pose()[0, 3] - 0.45  # the scene is moved into the placement region
    world.close()
    world, robot = robot_world(rx60, scene(-shift), use_rig=False)
    assert abs(world.objects[1].pose()[0, 3] - drop[0]) < 0.01
    lower = robot.interface.drop_tcp.copy()
    lower[2, 3] = 0.11  # the held box's bottom reaches the large box's top (10 cm)
    robot.interface = dataclasses.replace(robot.interface, drop_tcp=lower)
    try:
        g = top_grasp(world.objects[0], rx60.capabilities)
        res = GraspExecutor(robot).execute(g.tcp, g.aperture)
        assert res.label is Outcome.SUCCESSFUL, res.reason
        assert "set down on what already lies in the drop zone" in res.reason
        assert res.ground_truth.in_drop_zone and "lower" in res.timings
    finally:
        world.close()


def test_inside_out_grasp_opens_in_a_cup(rx60, world_with):
    world, robot = world_with("cup")
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = world.objects[0].pose()[:3, 3] + [0.0, 0.0, 0.07]
    res = GraspExecutor(robot).execute(T, 0.0, sense=-1)
    assert res.label is Outcome.SUCCESSFUL, res.reason
    assert res.ground_truth.truth is Truth.HELD
    assert res.apertures["closed"] < rx60.capabilities.max_aperture - 0.01


def test_rim_pinch_of_a_cup(rx60, world_with):
    world, robot = world_with("cup")
    g = rim_grasp(world.objects[0], rx60.capabilities, angle=0.5)
    res = GraspExecutor(robot).execute(g.tcp, g.aperture)
    assert res.label is Outcome.SUCCESSFUL and res.ground_truth.truth is Truth.HELD


def test_a_shallow_grip_on_a_heavy_box_is_unstable(rx60, world_with):
    world, robot = world_with("heavy")
    g = top_grasp(world.objects[0], rx60.capabilities)
    T = g.tcp.copy()
    T[2, 3] = world.objects[0].bounds()[1, 2] + rx60.capabilities.grasp_depth - 0.002
    res = GraspExecutor(robot).execute(T, g.aperture)
    assert res.label is Outcome.UNSTABLE, res.reason
    assert res.ground_truth.truth is Truth.SLIPPED
    assert res.ground_truth.gripped_object == "heavy"


def test_missing_the_object_is_unsuccessful(rx60, world_with):
    world, robot = world_with("box_small")
    g = top_grasp(world.objects[0], rx60.capabilities)
    T = g.tcp.copy()
    T[1, 3] += 0.06  # beside the box
    res = GraspExecutor(robot).execute(T, g.aperture)
    assert res.label is Outcome.UNSUCCESSFUL and res.ground_truth.truth is Truth.MISSED
    assert abs(res.apertures["closed"]) < robot.interface.hand.tolerance


def test_landing_on_a_box_too_wide_for_the_opening_is_a_collision(rx60, world_with):
    world, robot = world_with("box_medium")  # 60 × 90 mm
    g = top_grasp(world.objects[0], rx60.capabilities)
    res = GraspExecutor(robot).execute(_turned(g.tcp, math.pi / 2), 0.05)
    assert res.label is Outcome.COLLISION, res.reason
    assert res.ground_truth.truth is Truth.COLLISION
    assert "back_off" in res.timings and res.phase == "home"
    f, t = res.ft_residual_max["approach"]
    assert f > GraspExecutor(robot).config.thresholds.force
    assert np.abs(robot.q - rx60.home).max() < 0.02


def test_an_unreachable_grasp_is_aborted_without_moving(rx60, world_with):
    world, robot = world_with("box_small")
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [2.5, 0.0, 0.1]
    res = GraspExecutor(robot).execute(T, 0.05)
    assert res.label is Outcome.ABORTED and "no IK solution" in res.reason
    assert res.ground_truth.truth is Truth.NONE and res.ground_truth.moved_objects == []
    assert np.abs(robot.q - rx60.home).max() < 1e-3


def test_a_given_joint_path_is_followed(rx60, world_with):
    world, robot = world_with("box_small")
    g = top_grasp(world.objects[0], rx60.capabilities)
    kin = rx60.kinematics
    approach = g.tcp.copy()
    approach[:3, 3] -= rx60.capabilities.approach_distance * g.tcp[:3, 2]
    q_app = kin.ik(approach, seed=robot.q).q
    via = 0.5 * (robot.q + q_app) + np.array([0.2, -0.1, 0.0, 0.0, 0.0, 0.0])
    res = GraspExecutor(robot).execute(g.tcp, g.aperture, path=np.array([robot.q, via, q_app]))
    assert res.label is Outcome.SUCCESSFUL, res.reason


def test_a_diverging_simulation_is_aborted_and_the_world_reset(rx60, world_with, monkeypatch,
                                                              tmp_path):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    world, robot = world_with("box_small")
    g = top_grasp(world.objects[0], rx60.capabilities)
    before = world.objects[0].pose()
    q0 = robot.q
    calls = {"n": 0}
    original = SimRobot.command_arm

    def bad(self, q):
        calls["n"] += 1
        original(self, q if calls["n"] < 600 else q * np.nan)  # NaN targets mid-approach

    monkeypatch.setattr(SimRobot, "command_arm", bad)
    res = GraspExecutor(robot).execute(g.tcp, g.aperture)
    assert res.label is Outcome.ABORTED and "diverged" in res.reason, res.reason
    assert np.allclose(robot.q, q0) and np.allclose(world.objects[0].pose(), before)
    monkeypatch.setattr(SimRobot, "command_arm", original)
    again = GraspExecutor(robot).execute(g.tcp, g.aperture)
    assert again.label is Outcome.SUCCESSFUL, again.reason


def test_an_object_knocked_away_is_reported_not_raised(rx60, world_with):
    world, robot = world_with("can")
    p = world.objects[0].pose()[:3, 3]
    T = np.eye(4)  # top-down, one jaw landing on the can's rim
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p + [0.03, 0.0, 0.08]
    res = GraspExecutor(robot).execute(T, 0.02)
    assert res.label in set(Outcome) and res.reason
    mujoco.mj_forward(world.model, world.data)
    assert np.all(np.isfinite(world.data.qpos))


def test_the_carried_objects_contacts_are_measured_only_while_carried(rx60, world_with):
    """The runner sums the contact forces on the payload's geoms from other objects and the
    surfaces: a box resting on the floor presses it with its weight; nothing is counted when
    no payload is set, and a clean carry in an empty scene records (almost) none."""
    from ega.execution.ftmonitor import FTMonitor
    from ega.execution.motion import MotionRunner

    world, robot = world_with("box_small")
    runner = MotionRunner(robot, FTMonitor(robot))
    assert runner.run(None, 0.1).payload_contact_force == 0.0
    mask = np.zeros(world.model.ngeom, dtype=bool)
    mask[list(world.objects[0].geom_ids)] = True
    runner.payload = mask
    weight = world.objects[0].definition.mass * 9.81
    assert runner.run(None, 0.1).payload_contact_force == pytest.approx(weight, rel=0.3)
    g = top_grasp(world.objects[0], rx60.capabilities)
    res = GraspExecutor(robot).execute(g.tcp, g.aperture)
    assert res.ground_truth.truth is Truth.HELD
    assert res.ground_truth.carry_contact_force < 0.2 * weight  # it touched nothing on the way


def test_an_arm_beside_a_torso_rises_in_joint_space_where_a_straight_line_cannot():
    """ARMAR-III with the hand straight down at 0.95 m cannot rise 20 cm in a straight line
    from its configuration there; another configuration up there is reached in joint space,
    the TCP never going down and staying near the vertical."""
    from ega.execution import robot_world
    from ega.execution.executor import RISE_DRIFT
    from ega.plugins.manager import get_plugin_manager
    from ega.robot.trajectory import cartesian_path
    from ega.sim.scene import Scene

    armar = get_plugin_manager().embodiments.get("armar3").factory()
    world, robot = robot_world(armar, Scene("empty", 0, ()))
    try:
        ex = GraspExecutor(robot)
        down = np.eye(4)
        down[:3, :3] = np.diag([1.0, -1.0, -1.0])
        down[:3, 3] = (0.50, -0.33, 0.95)
        q = ex.kin.ik(down, seed=armar.home, max_attempts=6).q
        up = ex.kin.fk(q)
        up[2, 3] = 1.15
        assert cartesian_path(ex.kin, q, up, ex.config.motion) is None
        bent = ex._bent_rise(q, up)
        assert bent is not None
        tcp = np.array([ex.kin.fk(qk)[:3, 3] for qk in bent])
        assert np.all(np.diff(tcp[:, 2]) > -1e-3) and abs(tcp[-1, 2] - 1.15) < 1e-3
        assert np.linalg.norm(tcp[:, :2] - tcp[0, :2], axis=1).max() <= RISE_DRIFT
        assert np.abs(np.diff(bent, axis=0)).max() <= ex.config.motion.max_joint_jump
    finally:
        world.close()
