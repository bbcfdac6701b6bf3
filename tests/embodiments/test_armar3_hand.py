"""The armar3 hand in MuJoCo: pneumatic closing and opening, preshapes, couplings, aperture."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ega.embodiments.armar3_hand import Armar3Hand
from ega.embodiments.armar3_hand import params as P
from ega.embodiments.armar3_hand.tree import COUPLINGS, HAND_JOINTS

from .rx60_helpers import warnings


@pytest.fixture(scope="module")
def robot() -> Armar3Hand:
    return Armar3Hand()


@pytest.fixture()
def sim(robot):
    """The robot at home with the recommended options, the hand open."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    spec.option.timestep = 0.002
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[[model.joint(n).qposadr[0] for n in robot.arm_joints]] = robot.home
    for n, q in zip(robot.arm_joints, robot.home, strict=True):
        data.ctrl[model.actuator(n).id] = q
    for j, q in robot.hand.open_configuration().items():
        data.qpos[model.joint(j).qposadr[0]] = q
    data.ctrl[_acts(model, robot)] = robot.hand.open_ctrl
    mujoco.mj_forward(model, data)
    return model, data


def _acts(model, robot) -> list[int]:
    return [model.actuator(a).id for a in robot.hand.actuators]


def _run(model, data, seconds: float, check=None) -> None:
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)
        if check is not None:
            check(data)


def sensed(robot, data) -> float:
    """Aperture from the hand's own ``jointpos`` sensors."""
    return robot.hand.aperture([data.sensor(f"{j}_pos").data[0] for j in HAND_JOINTS])


def test_apertures_of_the_hand(robot):
    h = robot.hand
    assert h.closed_aperture == pytest.approx(0.002, abs=0.001)  # fingertips ≈2 mm apart
    assert h.open_aperture == pytest.approx(0.182, abs=0.002)
    assert h.closed_aperture < robot.capabilities.pinch_aperture < robot.capabilities.max_aperture
    for d in (0.01, 0.04, 0.09, 0.15):
        assert h.aperture_of(h.configuration(d)) == pytest.approx(d, abs=1e-6)


def test_numpy_aperture_equals_the_mujoco_fingertip_sites(robot, sim):
    model, data = sim
    hand = [model.joint(j).qposadr[0] for j in HAND_JOINTS]
    rng = np.random.default_rng(1)
    for _ in range(10):
        data.qpos[hand] = rng.uniform(0.0, P.PINCH_CLOSED, len(hand))
        mujoco.mj_kinematics(model, data)
        tips = {f: data.site_xpos[model.site(f"{f}_tip").id] for f in ("thumb", "index", "middle")}
        d = np.linalg.norm(tips["thumb"] - 0.5 * (tips["index"] + tips["middle"]))
        assert robot.hand.aperture(data.qpos[hand]) == pytest.approx(d, abs=1e-6)


def test_closing_on_nothing_reaches_fully_closed_and_opening_fully_open(robot, sim):
    model, data = sim
    h = robot.hand
    acts = _acts(model, robot)
    data.ctrl[acts] = h.close_ctrl
    _run(model, data, 1.0)
    assert sensed(robot, data) == pytest.approx(h.closed_aperture, abs=1e-3)
    for j in ("thumb_j0", "index_j0", "middle_j0"):
        assert data.joint(j).qpos[0] == pytest.approx(P.PINCH_CLOSED, abs=np.radians(0.5))
    for j in ("ring_j0", "pinky_j1"):  # tucked
        assert data.joint(j).qpos[0] == pytest.approx(P.TUCKED_ANGLE, abs=np.radians(1.0))
    assert data.ncon == 0  # the pads stop ≈2 mm apart: "closed" never depends on contact
    data.ctrl[acts] = h.open_ctrl
    _run(model, data, 1.5)
    assert sensed(robot, data) == pytest.approx(h.open_aperture, abs=1e-3)
    assert abs(data.joint("palm").qpos[0]) < np.radians(0.5)
    assert warnings(data) == {}


def test_preshapes_reach_their_aperture_open_loop(robot, sim):
    model, data = sim
    acts = _acts(model, robot)
    for d in (0.09, 0.04, 0.12):
        data.ctrl[acts] = robot.hand.preshape_ctrl(d)
        _run(model, data, 1.5)
        assert sensed(robot, data) == pytest.approx(d, abs=2e-3)
    assert robot.hand.preshape_ctrl(1.0) == robot.hand.open_ctrl


def test_couplings_hold_under_random_pressures(robot, sim):
    model, data = sim
    acts = _acts(model, robot)
    rng = np.random.default_rng(4)
    worst = [0.0]

    def check(d):
        for lead, follow in (v for v in COUPLINGS.values() if len(v) == 2):
            worst[0] = max(worst[0], abs(d.joint(follow).qpos[0] - d.joint(lead).qpos[0]))

    for _ in range(10):
        data.ctrl[acts] = rng.random(len(acts))
        _run(model, data, 0.1, check)
    assert np.degrees(worst[0]) < 0.5  # each J1 follows its J0 (MuJoCo equality)
    assert warnings(data) == {}


def test_closing_on_a_plate_stops_between_the_limits_with_a_pinch_force(robot, sim):
    """A fixed 10 mm plate between the pads: the fingers stop on it, pressing."""
    model, data = sim
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    site = model.site("tcp").id
    T = np.eye(4)
    T[:3, :3] = data.site_xmat[site].reshape(3, 3)
    T[:3, 3] = data.site_xpos[site]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, T[:3, :3].ravel())
    spec.worldbody.add_geom(name="plate", type=mujoco.mjtGeom.mjGEOM_BOX,
                            size=[0.005, 0.03, 0.03], pos=T[:3, 3], quat=quat)
    model2 = spec.compile()
    data2 = mujoco.MjData(model2)
    data2.qpos[:] = data.qpos
    data2.ctrl[:] = data.ctrl
    data2.ctrl[_acts(model2, robot)] = robot.hand.close_ctrl
    _run(model2, data2, 1.0)
    a = sensed(robot, data2)
    assert 0.008 < a < 0.030  # between the limits: something is held
    plate = model2.geom("plate").id
    normal = 0.0
    for i in range(data2.ncon):
        c = data2.contact[i]
        if plate in (c.geom1, c.geom2):
            f6 = np.zeros(6)
            mujoco.mj_contactForce(model2, data2, i, f6)
            normal += f6[0]
    assert 10.0 < normal < 80.0  # thumb vs index + middle, a few N each at full pressure
