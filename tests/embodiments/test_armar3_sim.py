"""armar3 in the MuJoCo world: its SimulationInterface, the counter, and one real pinch."""

from __future__ import annotations

import numpy as np
import pytest

from ega.embodiments.armar3_hand import Armar3Hand
from ega.sim import Placement, Scene, library
from ega.sim.embodiment import SimulatedEmbodiment

execution = pytest.importorskip("ega.execution")


@pytest.fixture(scope="module")
def robot() -> Armar3Hand:
    return Armar3Hand()


def test_simulation_interface_is_complete(robot):
    assert isinstance(robot, SimulatedEmbodiment)
    sim = robot.simulation()
    assert sim.prefix == "armar3/" and sim.rig is not None
    assert sim.hand.actuators == ("palm", "thumb", "index", "middle", "ring", "pinky")
    assert len(sim.hand.joints) == 11 and len(sim.hand.close_ctrl) == 6
    assert sim.tool_mass == pytest.approx(0.9)
    assert sim.hand.closed_aperture < 0.003 and sim.hand.open_aperture > 0.18


def test_box_on_the_counter_is_pinched_lifted_and_sensed_successful(robot):
    """Thumb against index + middle, top-down, on a 40 × 60 × 40 mm box on the counter."""
    scene = Scene("armar3-box", 0, (Placement(library.get("box_small"), (0.45, -0.25, 0.0),
                                              (0.0, 0.0, 0.7)),), table=robot.counter())
    world, sim_robot = execution.robot_world(robot, scene)
    try:
        assert sim_robot.aperture() == pytest.approx(robot.hand.open_aperture, abs=2e-3)
        g = execution.top_grasp(world.objects[0], robot.capabilities,
                                surface_height=scene.surface_height)
        res = execution.GraspExecutor(sim_robot).execute(g.tcp, g.aperture)
        assert res.label is execution.Outcome.SUCCESSFUL, res.reason
        assert res.ground_truth.truth is execution.Truth.HELD, res.ground_truth
        assert 0.035 < res.apertures["closed"] < 0.045  # the box's 40 mm side, pads pressing
    finally:
        world.close()


def test_the_head_rig_replaces_the_scene_rig(robot):
    scene = Scene("armar3-empty", table=robot.counter())
    world, _ = execution.robot_world(robot, scene, settle=False)
    try:
        left, _ = robot.simulation().rig.camera_poses()
        assert world.rig.config == robot.simulation().rig
        assert np.allclose(world.rig.calibration.left.T_world_camera, left)
        cam = world.model.camera("rig_left").id
        assert np.allclose(world.data.cam_xpos[cam], left[:3, 3], atol=1e-9) or \
            np.allclose(world.model.cam_pos[cam], left[:3, 3], atol=1e-9)
    finally:
        world.close()
