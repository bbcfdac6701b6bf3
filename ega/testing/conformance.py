"""The embodiment conformance suite (collected by the :mod:`ega.testing` plugin).

Every test takes ``ega_embodiment`` (one registered embodiment, built by its factory) and
checks one promise of :class:`ega.sim.embodiment.SimulatedEmbodiment`: the models load and
agree, IK and the virtual-finger mapping are sound, the hand opens and closes, and the
executor senses the paper's outcomes on three reference attempts. One embodiment's run takes
a few seconds (well under a minute on 2 cores).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import mujoco
import numpy as np
import pytest

from ega.execution import GraspExecutor, Outcome, Truth, robot_world, top_grasp
from ega.execution.known_grasps import grasp_turns, reachable, workspace_scene
from ega.execution.robot import SimRobot
from ega.geometry.oppositions import CLOSE, OPEN, Oppositions
from ega.plugins.manager import get_plugin_manager
from ega.sim import Scene, library
from ega.sim.embodiment import SimulatedEmbodiment, require_simulated
from ega.sim.world import World

N_FK = 20
FK_POSITION_TOL = 1e-3
FK_ANGLE_TOL = math.radians(0.5)


@pytest.fixture(scope="module")
def ega_embodiment(ega_embodiment_name: str) -> SimulatedEmbodiment:
    """The embodiment under test."""
    emb = get_plugin_manager().embodiments.get(ega_embodiment_name).factory()
    return require_simulated(emb)


@pytest.fixture(scope="module")
def ega_empty_world(ega_embodiment: SimulatedEmbodiment
                    ) -> Iterator[tuple[World, SimRobot]]:
    """The robot alone with its work surface (the floor, or a table at the workspace)."""
    world, robot = robot_world(ega_embodiment, workspace_scene(ega_embodiment.workspace))
    yield world, robot
    world.close()


def _angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(Ra.T @ Rb) - 1.0) / 2.0, -1.0, 1.0)))


def _centre(emb: SimulatedEmbodiment) -> np.ndarray:
    lo, hi = np.asarray(emb.workspace, float)
    return 0.5 * (lo + hi)


def _top_down(emb: SimulatedEmbodiment, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p
    return reachable(emb, T)


def _new_warnings(data: mujoco.MjData, before: np.ndarray) -> list[str]:
    now = np.array([w.number for w in data.warning])
    return [mujoco.mjtWarning(i).name for i in np.flatnonzero(now > before)]


def test_urdf_loads_in_pinocchio_with_collision_geometry(ega_embodiment):
    kin = ega_embodiment.kinematics
    assert kin.collision_model.ngeoms > 0, "the URDF has no collision geometry"
    assert kin.model.existFrame(ega_embodiment.tcp_frame)
    assert kin.within_limits(ega_embodiment.home), "home lies outside the joint limits"
    assert not kin.self_collision(ega_embodiment.home), "home is in self-collision"


def test_mjcf_runs_one_second_of_random_control_without_warnings(ega_empty_world):
    world, robot = ega_empty_world
    m, d = world.model, world.data
    world.reset()
    before = np.array([w.number for w in d.warning])
    rng = np.random.default_rng(7)
    ids = np.concatenate([robot.arm_ctrl, robot.hand_ctrl])
    lo, hi = m.actuator_ctrlrange[ids].T
    for k in range(int(round(1.0 / m.opt.timestep))):
        if k % 50 == 0:
            d.ctrl[ids] = lo + rng.random(len(ids)) * (hi - lo)
        mujoco.mj_step(m, d)
    assert _new_warnings(d, before) == []
    assert np.all(np.isfinite(d.qpos))
    world.reset()


def test_tcp_frame_of_pinocchio_equals_mujoco(ega_embodiment, ega_empty_world):
    world, robot = ega_empty_world
    kin = ega_embodiment.kinematics
    m, d = world.model, world.data
    rng = np.random.default_rng(3)
    try:
        for q in kin.random_configuration(rng, N_FK):
            d.qpos[robot.arm_qpos] = q
            mujoco.mj_kinematics(m, d)
            T_pin, T_mj = kin.fk(q), robot.tcp_pose()
            assert np.linalg.norm(T_pin[:3, 3] - T_mj[:3, 3]) < FK_POSITION_TOL, q
            assert _angle(T_pin[:3, :3], T_mj[:3, :3]) < FK_ANGLE_TOL, q
    finally:
        world.reset()


def test_arm_joint_ranges_of_mujoco_equal_pinocchio(ega_embodiment, ega_empty_world):
    """The planner and the simulator agree on how far each arm joint goes (a hinge range
    written in radians but read as degrees leaves the simulated arm at ±6°)."""
    world, robot = ega_empty_world
    m, kin = world.model, ega_embodiment.kinematics
    for k, name in enumerate(robot.interface.arm_joints):
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, robot.interface.prefix + name)
        if not m.jnt_limited[jid]:
            continue
        lo, hi = m.jnt_range[jid]
        assert lo <= kin.lower[k] + 1e-6 and hi >= kin.upper[k] - 1e-6, (
            f"arm joint {name!r}: MuJoCo range [{lo:.4g}, {hi:.4g}] is narrower than the "
            f"URDF's [{kin.lower[k]:.4g}, {kin.upper[k]:.4g}] (degrees vs radians?)")


def test_ik_round_trip(ega_embodiment):
    kin = ega_embodiment.kinematics
    rng = np.random.default_rng(11)
    for q in kin.random_configuration(rng, 10):
        T = kin.fk(q)
        seed = kin.clip(q + rng.normal(0.0, 0.1, q.shape))
        res = kin.ik(T, seed=seed)
        assert res.success, f"IK failed for a reachable pose (q = {np.round(q, 3)})"
        T2 = kin.fk(res.q)
        assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-3
        assert _angle(T2[:3, :3], T[:3, :3]) < math.radians(0.1)


def _oppositions(d: float, n_per_type: int, rng: np.random.Generator) -> Oppositions:
    from scipy.spatial.transform import Rotation

    n = 4 * n_per_type
    tcp = np.tile(np.eye(4), (n, 1, 1))
    tcp[:, :3, :3] = Rotation.random(n, random_state=int(rng.integers(1 << 30))).as_matrix()
    tcp[:, :3, 3] = rng.uniform([0.3, -0.2, 0.0], [0.5, 0.2, 0.2], (n, 3))
    ega = np.repeat(np.arange(1, 5), n_per_type).astype(np.int8)
    return Oppositions(
        tcp=tcp, aperture=np.where(ega == 2, 0.0, d), sense=np.where(ega == 2, OPEN, CLOSE)
        .astype(np.int8), ega=ega, parents=np.zeros((n, 2), np.int64),
        contours=np.zeros((n, 2), np.int64), normal=-tcp[:, :3, 2],
        parent_distance=np.full(n, 0.5 * d), source=np.arange(n, dtype=np.int64))


def test_virtual_finger_mapping_gives_right_handed_frames_per_claimed_ega(ega_embodiment):
    caps = ega_embodiment.capabilities
    core = _oppositions(0.6 * caps.max_aperture, 5, np.random.default_rng(5))
    grasps = ega_embodiment.realise(core)
    R = grasps.tcp[:, :3, :3]
    assert np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3), atol=1e-9), "not orthonormal"
    assert np.allclose(np.linalg.det(R), 1.0), "not right-handed"
    assert np.allclose(np.cross(R[:, :, 2], R[:, :, 0]), R[:, :, 1], atol=1e-9), "Y ≠ Z × X"
    assert np.all((grasps.source >= 0) & (grasps.source < len(core)))
    assert np.all(grasps.ega == core.ega[grasps.source])
    got = set(np.unique(grasps.ega).tolist())
    assert got == set(caps.ega_types), f"realised EGA types {got}, claimed {caps.ega_types}"
    assert np.all((grasps.aperture >= 0.0) & (grasps.aperture <= caps.max_aperture + 1e-12))


def test_aperture_opens_and_closes_within_its_limits(ega_empty_world):
    world, robot = ega_empty_world
    hand = robot.interface.hand
    world.reset()
    runner = GraspExecutor(robot).runner
    lo, hi = hand.closed_aperture, hand.open_aperture
    try:
        for ctrl, target in ((hand.close_ctrl, lo), (hand.open_ctrl, hi),
                             (hand.preshape(0.5 * (lo + hi)), 0.5 * (lo + hi))):
            robot.command_hand(ctrl)
            runner.run(None, hand.close_time)
            a = robot.aperture()
            assert abs(a - target) <= 2 * hand.tolerance, (a, target)
            assert lo - hand.tolerance <= a <= hi + hand.tolerance
    finally:
        world.reset()


def _box_scene(emb: SimulatedEmbodiment) -> Scene:
    caps = emb.capabilities
    fits = [n for n in ("box_small", "block", "block_long")
            if min(library.get(n).size[:2]) + 0.015 < caps.max_aperture]
    if not fits:
        pytest.skip(f"no library box fits a {caps.max_aperture * 1e3:.0f} mm hand")
    c = _centre(emb)
    return workspace_scene(emb.workspace, ((library.get(fits[0]), c[0], c[1], 0.0),),
                           "conformance-box")


def test_box_grasp_from_its_geometry_is_sensed_successful_and_really_lifted(ega_embodiment):
    world, robot = robot_world(ega_embodiment, _box_scene(ega_embodiment))
    try:
        g = top_grasp(world.objects[0], ega_embodiment.capabilities,
                      world.scene.surface_height)
        tcp = reachable(ega_embodiment, g.tcp, grasp_turns(world.objects[0]))
        res = GraspExecutor(robot).execute(tcp, g.aperture)
        assert res.label is Outcome.SUCCESSFUL, res.reason
        assert res.ground_truth.truth is Truth.HELD, res.ground_truth
        assert res.ground_truth.lifted_object == world.objects[0].name
    finally:
        world.close()


def test_closing_on_empty_air_is_sensed_unsuccessful(ega_embodiment, ega_empty_world):
    world, robot = ega_empty_world
    world.reset()
    p = _centre(ega_embodiment)
    p[2] = world.scene.surface_height + 0.15
    res = GraspExecutor(robot).execute(_top_down(ega_embodiment, p),
                                       0.5 * ega_embodiment.capabilities.max_aperture)
    assert res.label is Outcome.UNSUCCESSFUL, res.reason
    assert res.ground_truth.truth is Truth.MISSED
    world.reset()


def test_driving_the_hand_into_the_floor_is_sensed_collision(ega_embodiment, ega_empty_world):
    world, robot = ega_empty_world
    world.reset()
    p = _centre(ega_embodiment)
    p[2] = world.scene.surface_height - 0.02
    res = GraspExecutor(robot).execute(_top_down(ega_embodiment, p),
                                       0.5 * ega_embodiment.capabilities.max_aperture)
    assert res.label is Outcome.COLLISION, res.reason
    assert res.ground_truth.surface_contact and res.ground_truth.truth is Truth.COLLISION
    home = np.asarray(ega_embodiment.home, float)
    assert np.abs(robot.q - home).max() < 0.05, "the robot did not return home"
    world.reset()


@pytest.mark.slow
def test_box_grasps_at_random_poses_are_successful(ega_embodiment):
    """The long version of the box test: six poses around the workspace centre (±4 cm,
    ±0.5 rad)."""
    rng = np.random.default_rng(21)
    caps = ega_embodiment.capabilities
    failures = []
    for _ in range(6):
        c = _centre(ega_embodiment)[:2] + rng.uniform(-0.04, 0.04, 2)
        scene = workspace_scene(ega_embodiment.workspace,
                                ((library.get("box_small"), c[0], c[1],
                                  rng.uniform(-0.5, 0.5)),), "conformance-boxes")
        world, robot = robot_world(ega_embodiment, scene)
        g = top_grasp(world.objects[0], caps, world.scene.surface_height)
        tcp = reachable(ega_embodiment, g.tcp, grasp_turns(world.objects[0]))
        res = GraspExecutor(robot).execute(tcp, g.aperture)
        if res.label is not Outcome.SUCCESSFUL or res.ground_truth.truth is not Truth.HELD:
            failures.append((np.round(c, 3).tolist(), res.label.value, res.reason))
        world.close()
    assert failures == []
