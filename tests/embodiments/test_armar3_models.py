"""The armar3 model files: they load, agree with each other and with KIT's published numbers."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ega.embodiments.armar3_hand import Armar3Hand, modelgen
from ega.embodiments.armar3_hand.tree import COUPLINGS, HAND_JOINTS

from .rx60_helpers import rotation_angle, warnings

# Simox ArmarIII-RightArm.xml / RightHand.xml (robot-facts §4), written out independently.
SIMOX_LIMITS_DEG = [(-106.94, 80), (-13.85, 94.62), (-108.11, 73.94), (-114.58, 55),
                    (-69.65, 108.25), (-29.18, 29.88), (-30.9, 50.87)]
SIMOX_TCP_PRECISION = np.array([-0.084, 0.0, 0.144])  # in "Hand R Base", pitch −45°


@pytest.fixture(scope="module")
def robot() -> Armar3Hand:
    return Armar3Hand()


def _compile(robot: Armar3Hand, recommended: bool) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    if recommended:
        spec.option.timestep = 0.002
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
    return spec.compile()


@pytest.fixture(scope="module", params=["default-options", "recommended-options"])
def model(robot, request) -> mujoco.MjModel:
    return _compile(robot, request.param == "recommended-options")


def at_home(robot: Armar3Hand, model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[[model.joint(n).qposadr[0] for n in robot.arm_joints]] = robot.home
    for n, q in zip(robot.arm_joints, robot.home, strict=True):
        data.ctrl[model.actuator(n).id] = q
    for j, q in robot.hand.open_configuration().items():
        data.qpos[model.joint(j).qposadr[0]] = q
    mujoco.mj_forward(model, data)
    return data


def test_model_files_are_generated_from_params():
    assert modelgen.main(["--check"]) == 0, "run python -m ega.embodiments.armar3_hand.modelgen"


def test_urdf_loads_in_pinocchio_with_collision_geometry(robot):
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    geom = pin.buildGeomFromUrdf(model, str(robot.urdf_path), pin.COLLISION)
    assert model.nq == 7 + 11  # the mimic joints load as ordinary joints
    assert geom.ngeoms >= 25
    names = {f.name for f in model.frames}
    assert {"tcp", "ft", "thumb_tip", "index_tip", "middle_tip", *robot.arm_joints,
            *HAND_JOINTS} <= names
    kin = robot.kinematics
    assert kin.nq == 7 and len(kin.collision_model.collisionPairs) > 50
    assert not kin.self_collision(robot.home) and not kin.self_collision(robot.rest)


def test_urdf_mimics_are_the_couplings(robot):
    root = ET.parse(robot.urdf_path).getroot()
    mimics = {j.get("name"): j.find("mimic").get("joint") for j in root.iter("joint")
              if j.find("mimic") is not None}
    expected = {b: a for a, b in (v for v in COUPLINGS.values() if len(v) == 2)}
    assert mimics == expected and len(mimics) == 5


def test_mjcf_compiles_and_runs_random_control_without_warnings(robot, model):
    assert (model.nu, model.neq, model.ntendon) == (7 + 6, 5, 5)
    data = at_home(robot, model)
    rng = np.random.default_rng(7)
    lo, hi = model.actuator_ctrlrange.T
    for k in range(int(round(1.0 / model.opt.timestep))):
        if k % 50 == 0:
            data.ctrl[:] = lo + rng.random(model.nu) * (hi - lo)
        mujoco.mj_step(model, data)
    assert warnings(data) == {}
    assert np.all(np.isfinite(data.qpos))


def test_tcp_of_pinocchio_equals_tcp_site_of_mujoco(robot, model):
    data = mujoco.MjData(model)
    kin = robot.kinematics
    site = model.site("tcp").id
    arm = [model.joint(n).qposadr[0] for n in robot.arm_joints]
    hand = [model.joint(j).qposadr[0] for j in HAND_JOINTS]
    rng = np.random.default_rng(3)
    for q in kin.random_configuration(rng, 20):
        data.qpos[arm] = q
        data.qpos[hand] = rng.uniform(0.0, 0.6, len(hand))  # the TCP sits on the palm
        mujoco.mj_kinematics(model, data)
        T = kin.fk(q)
        assert np.linalg.norm(T[:3, 3] - data.site_xpos[site]) < 1e-3
        assert math.degrees(rotation_angle(T[:3, :3], data.site_xmat[site].reshape(3, 3))) < 0.5


def test_dimensions_match_kits_model(robot):
    kin = robot.kinematics
    q = np.zeros(7)
    p = {f: kin.frame_pose(q, f)[:3, 3] for f in ("shoulder_1", "elbow", "underarm", "wrist_1",
                                                  "hand_base", "tcp")}
    assert p["shoulder_1"] == pytest.approx([0.123, -0.232, 1.375])  # 0.89 + 0.485 m
    assert p["elbow"] - p["shoulder_1"] == pytest.approx([0, -0.020, -0.310])  # a 20, d −310
    assert np.linalg.norm(p["wrist_1"] - p["elbow"]) == pytest.approx(0.2325)  # 7.5 − 240 mm
    H = kin.frame_pose(q, "hand_base")
    T_tcp = np.linalg.inv(H) @ kin.frame_pose(q, "tcp")
    assert np.linalg.norm(T_tcp[:3, 3] - SIMOX_TCP_PRECISION) < 0.005
    pitch = math.degrees(math.atan2(T_tcp[0, 2], T_tcp[2, 2]))  # Z_TCP in the hand's xz plane
    assert pitch == pytest.approx(-45.0) and T_tcp[:3, 1] == pytest.approx([0, 1, 0])
    assert np.allclose(kin.joint_limits, np.radians(SIMOX_LIMITS_DEG), atol=1e-6)
    assert np.allclose(kin.velocity_limits, 1.0)


def test_wrist_sensor_reads_the_hand_weight_at_rest(robot, model):
    data = at_home(robot, model)
    data.ctrl[[model.actuator(a).id for a in robot.hand.actuators]] = robot.hand.open_ctrl
    for _ in range(300):
        mujoco.mj_step(model, data)
    tool = sum(model.body(b).mass[0] for b in robot.mujoco.tool_bodies)
    assert tool == pytest.approx(0.10 + 0.40 + 0.15 + 10 * 0.025)
    force = data.sensor(robot.mujoco.force_sensor).data
    assert np.linalg.norm(force) == pytest.approx(tool * 9.81, rel=2e-2)


def test_robot_attaches_into_a_world_spec_and_scene_loads(robot):
    world = mujoco.MjSpec.from_string(
        "<mujoco><worldbody><geom name='floor' type='plane' size='2 2 0.1'/></worldbody>"
        "</mujoco>")
    arm = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    frame = world.worldbody.add_frame(pos=[0.1, -0.2, 0.0])
    frame.attach_body(arm.body(robot.mujoco.root_body), "armar3/", "")
    model = world.compile()
    for name in (*robot.mujoco.arm_actuators, *robot.hand.actuators):
        model.actuator("armar3/" + name)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    tcp = data.site_xpos[model.site("armar3/tcp").id]
    assert tcp == pytest.approx(robot.kinematics.fk(np.zeros(7))[:3, 3] + [0.1, -0.2, 0.0])
    scene = mujoco.MjModel.from_xml_path(str(robot.mjcf_path.parent / "scene.xml"))
    mujoco.mj_resetDataKeyframe(scene, mujoco.MjData(scene), scene.key("home").id)


def test_forearm_clears_the_upper_arm_over_the_whole_elbow_range(robot, model):
    """A link pair the joint limits let through each other would make every strongly bent
    configuration 'in self-collision' for the planner and a contact for MuJoCo."""
    kin = robot.kinematics
    geom = pin.buildGeomFromUrdf(kin.model, str(robot.urdf_path), pin.COLLISION)
    ids = {o.name.rsplit("_", 1)[0]: i for i, o in enumerate(geom.geometryObjects)}
    geom.addCollisionPair(pin.CollisionPair(ids["upperarm_link"], ids["underarm_link"]))
    gdata, data = pin.GeometryData(geom), kin.model.createData()
    mj = mujoco.MjData(model)
    arm = [model.joint(n).qposadr[0] for n in robot.arm_joints]
    upper, under = model.body("upperarm_link").id, model.body("underarm_link").id
    rng = np.random.default_rng(5)
    for elbow in np.linspace(kin.lower[3], kin.upper[3], 12):
        for q in kin.random_configuration(rng, 5):
            q[3] = elbow
            assert not pin.computeCollisions(kin.model, data, geom, gdata, q, True), elbow
            mj.qpos[arm] = q
            mujoco.mj_forward(model, mj)
            bodies = {frozenset((model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]))
                      for c in mj.contact[:mj.ncon]}
            assert frozenset((upper, under)) not in bodies, elbow
