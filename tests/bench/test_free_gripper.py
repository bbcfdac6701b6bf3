"""``--free-gripper``: the rx60_parallel hand on the virtual chain (ega.sim.free_hand) builds, its
models agree, it passes the cheap conformance checks, and a pile bench runs with it."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest
from click.testing import CliRunner

from ega.cli import cli
from ega.embodiments.rx60_parallel import Rx60Parallel
from ega.execution import robot_world
from ega.execution.known_grasps import workspace_scene
from ega.sim.embodiment import SimulatedEmbodiment
from ega.sim.free_hand import FreeHand
from ega.sim.free_hand_models import VIRTUAL_JOINTS
from ega.testing import conformance as C


@pytest.fixture(scope="module")
def hand() -> FreeHand:
    return FreeHand(Rx60Parallel())


@pytest.fixture(scope="module")
def empty_world(hand):
    world, robot = robot_world(hand, workspace_scene(hand.workspace))
    yield world, robot
    world.close()


def test_the_wrapped_rx60_builds_as_a_simulated_embodiment(hand, empty_world):
    assert isinstance(hand, SimulatedEmbodiment) and hand.name == "rx60_parallel+free"
    assert hand.kinematics.arm_joints == VIRTUAL_JOINTS
    world, robot = empty_world
    m = world.model
    names = {m.body(b).name for b in range(m.nbody)}
    assert not any("arm_link" in n or "shoulder" in n for n in names), "the arm is still there"
    assert {"rx60/hand/pg70", "rx60/hand/jaw_left_link"} <= names
    np.testing.assert_allclose(robot.q, hand.home, atol=1e-9)
    T = hand.kinematics.fk(hand.home)
    np.testing.assert_allclose(T[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-9)  # down
    assert T[2, 3] > hand.workspace[1, 2]
    assert robot.aperture() == pytest.approx(hand.capabilities.max_aperture, abs=1e-6)
    # at rest the wrist sensor reads the tool's weight only, as on the arm
    np.testing.assert_allclose(robot.wrench(), robot.gravity_wrench(), atol=0.05)


def test_pinocchio_tcp_equals_mujoco_site(hand, empty_world):
    C.test_tcp_frame_of_pinocchio_equals_mujoco(hand, empty_world)


def test_kinematics_at_an_aperture_opens_the_jaws_and_keeps_the_tcp(hand):
    kin = hand.kinematics_at(0.05)
    assert kin.locked_positions == pytest.approx({"jaw_left": 0.025, "jaw_right": 0.025})
    np.testing.assert_allclose(kin.fk(hand.home), hand.kinematics.fk(hand.home), atol=1e-12)


def test_the_chain_turns_as_far_as_its_limits_in_the_simulator(hand, empty_world):
    C.test_arm_joint_ranges_of_mujoco_equal_pinocchio(hand, empty_world)
    world, robot = empty_world
    target = hand.home + np.array([0.0, 0.0, -0.1, 2.0, 0.4, -0.6])  # yaw 115°, tilted
    try:
        robot.command_arm(target)
        world.step(int(round(1.0 / world.model.opt.timestep)))
        np.testing.assert_allclose(robot.q, target, atol=2e-3)
        np.testing.assert_allclose(robot.tcp_pose(), hand.kinematics.fk(target), atol=2e-3)
    finally:
        world.reset()


def test_ik_round_trip_and_self_collision_free_home(hand):
    C.test_urdf_loads_in_pinocchio_with_collision_geometry(hand)
    C.test_ik_round_trip(hand)


def test_hand_and_known_box_grasp(hand, empty_world):
    C.test_mjcf_runs_one_second_of_random_control_without_warnings(empty_world)
    C.test_aperture_opens_and_closes_within_its_limits(empty_world)
    C.test_box_grasp_from_its_geometry_is_sensed_successful_and_really_lifted(hand)


def test_empty_air_and_floor_collision_are_sensed(hand, empty_world):
    C.test_closing_on_empty_air_is_sensed_unsuccessful(hand, empty_world)
    C.test_driving_the_hand_into_the_floor_is_sensed_collision(hand, empty_world)


def test_pile_bench_with_free_gripper_runs_and_stores_attempts(tmp_path):
    result = CliRunner().invoke(cli, ["bench", "pile", "--embodiment", "rx60_parallel",
                                      "--free-gripper", "--rounds", "1", "--attempts", "3",
                                      "--out", str(tmp_path), "--backend", "oracle", "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["free_gripper"] is True and doc["embodiment"] == "rx60_parallel"
    m = doc["variants"]["ega+verticality"]
    assert m["errors"] == 0 and 0 < m["attempts"] <= 3, doc["rounds"]
    (db_path,) = tmp_path.rglob("*.db")
    db = sqlite3.connect(db_path)
    (n,) = db.execute("SELECT COUNT(*) FROM attempts").fetchone()
    (config,) = db.execute("SELECT config FROM runs").fetchone()
    db.close()
    assert n == m["attempts"] and json.loads(config)["free_gripper"] is True
