"""The rx60_parallel model files: they load, agree with each other and with Stäubli's manual."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ega.embodiments.rx60_parallel import Rx60Parallel, modelgen

from .rx60_helpers import at_home, load_mjcf, rotation_angle, sensed_aperture, warnings

# Stäubli manual D28045004E §2.5.2, written out here independently of params.py.
MANUAL_LIMITS_DEG = [(-160, 160), (-127.5, 127.5), (-134.5, 134.5), (-270, 270),
                     (-109.5, 120.5), (-270, 270)]
MANUAL_SPEEDS_DEG_S = [287, 287, 319, 410, 320, 700]


@pytest.fixture(scope="module")
def robot() -> Rx60Parallel:
    return Rx60Parallel()


@pytest.fixture(scope="module", params=["default-options", "recommended-options"])
def mj(robot, request):
    return load_mjcf(robot, recommended=request.param == "recommended-options")


def test_model_files_are_generated_from_params():
    assert modelgen.main(["--check"]) == 0, "run python -m ega.embodiments.rx60_parallel.modelgen"


def test_urdf_loads_in_pinocchio_with_collision_geometry(robot):
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    geom = pin.buildGeomFromUrdf(model, str(robot.urdf_path), pin.COLLISION)
    assert model.nq == 8  # 6 arm joints + 2 jaws (the mimic jaw loads as a joint)
    assert geom.ngeoms >= 15
    names = {f.name for f in model.frames}
    assert {"tcp", "flange", "ft_sensor", "pg70", *robot.arm_joints} <= names
    assert {type(g.geometry).__name__ for g in geom.geometryObjects} <= {"Box", "Cylinder"}


def test_collision_model_has_self_collision_pairs_and_home_is_free(robot):
    kin = robot.kinematics
    assert len(kin.collision_model.collisionPairs) > 20
    assert not kin.self_collision(robot.home)


def test_mjcf_compiles_and_runs_random_position_control_without_warnings(robot, mj):
    model, _ = mj
    data = at_home(robot, model, 0.068)
    rng = np.random.default_rng(7)
    lo, hi = model.actuator_ctrlrange.T
    steps = int(round(1.0 / model.opt.timestep))
    for k in range(steps):
        if k % 50 == 0:
            data.ctrl[:] = lo + rng.random(model.nu) * (hi - lo)
        mujoco.mj_step(model, data)
    assert warnings(data) == {}
    assert np.all(np.isfinite(data.qpos))


def test_tcp_of_pinocchio_equals_tcp_site_of_mujoco(robot, mj):
    model, data = mj
    kin = robot.kinematics
    site = model.site(robot.mujoco.tcp_site).id
    arm = [model.joint(n).qposadr[0] for n in robot.arm_joints]
    rng = np.random.default_rng(3)
    for q in kin.random_configuration(rng, 20):
        data.qpos[arm] = q
        mujoco.mj_kinematics(model, data)
        T = kin.fk(q)
        assert np.linalg.norm(T[:3, 3] - data.site_xpos[site]) < 1e-3
        assert math.degrees(rotation_angle(T[:3, :3], data.site_xmat[site].reshape(3, 3))) < 0.5


def test_zero_pose_dimensions_match_the_manual(robot):
    kin = robot.kinematics
    q = np.zeros(6)
    z = {j: kin.frame_pose(q, j)[:3, 3] for j in ("joint2", "joint3", "joint5", "flange")}
    assert z["joint2"][2] == pytest.approx(0.341)  # shoulder height
    assert z["joint3"] == pytest.approx([0, 0.049, 0.341 + 0.290])  # lateral offset 49 mm
    assert z["joint5"][2] == pytest.approx(0.341 + 0.290 + 0.310)
    assert z["flange"] == pytest.approx([0, 0.049, 1.006])  # 341 + 290 + 310 + 65 mm
    # stretched forward (q2 = 90°): reach J2 -> flange = 600 + 65 mm
    flange = kin.frame_pose([0, math.pi / 2, 0, 0, 0, 0], "flange")[:3, 3]
    assert flange == pytest.approx([0.665, 0.049, 0.341])
    # the TCP: along the flange axis, 20 mm behind the fingertips
    tcp = kin.fk(q)
    assert np.allclose(tcp[:3, :3], np.eye(3))
    assert tcp[:3, 3] == pytest.approx([0, 0.049, 1.006 + 0.035 + 0.093 + 0.070 - 0.020])


def test_joint_limits_and_speeds_equal_the_manual(robot, mj):
    model, _ = mj
    limits = np.radians(MANUAL_LIMITS_DEG)
    speeds = np.radians(MANUAL_SPEEDS_DEG_S)
    kin = robot.kinematics
    assert np.allclose(kin.joint_limits, limits, atol=1e-6)
    assert np.allclose(kin.velocity_limits, speeds, atol=1e-4)
    assert np.allclose(robot.joint_limits, limits) and np.allclose(robot.joint_speeds, speeds)
    for name, lim in zip(robot.arm_joints, limits, strict=True):
        assert np.allclose(model.joint(name).range, lim, atol=1e-5)
        assert np.allclose(model.actuator(name).ctrlrange, lim, atol=1e-5)


def test_masses(robot, mj):
    model, _ = mj
    pmodel = robot.kinematics.full_model
    arm = ["base_link", "shoulder_link", "arm_link", "elbow_link", "forearm_link",
           "wrist_link", "flange"]
    assert sum(model.body(b).mass[0] for b in arm) == pytest.approx(44.0)  # manual: 44 kg
    total = sum(i.mass for i in pmodel.inertias)  # joint 0 (the universe) carries the base
    assert total == pytest.approx(model.body_subtreemass[0]) == pytest.approx(44.0 + 0.3 + 1.4)
    tool = sum(model.body(b).mass[0] for b in robot.mujoco.tool_bodies)
    assert tool == pytest.approx(1.4)


def test_gripper_closes_to_zero_and_opens_to_68_mm(robot, mj):
    model, _ = mj
    g = robot.gripper
    data = at_home(robot, model, 0.03)
    act = model.actuator(g.actuator).id
    data.ctrl[act] = g.close_ctrl
    for _ in range(int(1.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert abs(sensed_aperture(robot, data)) < 1e-3
    assert abs(data.sensor(g.aperture_sensor).data[0]) < 1e-3
    assert abs(data.actuator_force[act]) == pytest.approx(g.grip_force)  # constant force
    data.ctrl[act] = g.open_ctrl
    for _ in range(int(1.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert sensed_aperture(robot, data) == pytest.approx(0.068, abs=1e-3)
    data.ctrl[act] = g.preshape_ctrl(0.040)
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert sensed_aperture(robot, data) == pytest.approx(0.040, abs=1e-3)
    assert warnings(data) == {}


def test_wrist_force_torque_sensor_reads_the_tool_weight_at_rest(robot, mj):
    model, _ = mj
    data = at_home(robot, model, 0.068)
    for _ in range(200):
        mujoco.mj_step(model, data)
    tool = sum(model.body(b).mass[0] for b in robot.mujoco.tool_bodies)
    force = data.sensor(robot.mujoco.force_sensor).data
    assert np.linalg.norm(force) == pytest.approx(tool * 9.81, rel=1e-2)
    assert data.sensor(robot.mujoco.torque_sensor).data.shape == (3,)


def test_arm_holds_home_without_contacts(robot, mj):
    model, _ = mj
    data = at_home(robot, model, 0.068)
    for _ in range(500):
        mujoco.mj_step(model, data)
    arm = [model.joint(n).qposadr[0] for n in robot.arm_joints]
    assert np.abs(data.qpos[arm] - robot.home).max() < 1e-3
    assert data.ncon == 0
    tcp = data.site_xpos[model.site("tcp").id]
    assert robot.workspace[0, 0] <= tcp[0] <= robot.workspace[1, 0]
    assert data.site_xmat[model.site("tcp").id].reshape(3, 3)[:, 2] == pytest.approx([0, 0, -1],
                                                                                     abs=1e-3)


def test_robot_attaches_into_a_world_spec(robot):
    world = mujoco.MjSpec.from_string(
        "<mujoco><worldbody><geom name='floor' type='plane' size='2 2 0.1'/></worldbody>"
        "</mujoco>")
    arm = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    T = robot.base_pose.copy()
    T[:3, 3] = [0.1, -0.2, 0.0]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, T[:3, :3].ravel())
    frame = world.worldbody.add_frame(pos=T[:3, 3], quat=quat)
    frame.attach_body(arm.body(robot.mujoco.root_body), "rx60/", "")
    model = world.compile()
    data = mujoco.MjData(model)
    assert model.nu == 7 and model.neq == 1 and model.ntendon == 1
    for name in (robot.mujoco.force_sensor, robot.mujoco.torque_sensor,
                 *robot.gripper.jaw_sensors, robot.gripper.aperture_sensor):
        model.sensor("rx60/" + name)
    for name in (*robot.mujoco.arm_actuators, robot.gripper.actuator):
        model.actuator("rx60/" + name)
    mujoco.mj_kinematics(model, data)
    tcp = data.site_xpos[model.site("rx60/tcp").id]
    assert tcp == pytest.approx(T[:3, 3] + [0, 0.049, 1.184])


def test_standalone_scene_loads_with_a_home_keyframe(robot):
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path.parent / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(250):
        mujoco.mj_step(model, data)
    assert warnings(data) == {} and data.ncon == 0
    assert sensed_aperture(robot, data) == pytest.approx(0.068, abs=1e-3)
