"""ega.robot.kinematics (embodiment-agnostic) exercised on the rx60_parallel URDF."""

from __future__ import annotations

import numpy as np
import pytest

from ega.embodiments.rx60_parallel import Rx60Parallel
from ega.errors import EgaError, UnknownNameError
from ega.robot.ik import IKOptions, wrap_towards
from ega.robot.kinematics import Kinematics

from .rx60_helpers import rotation_angle


@pytest.fixture(scope="module")
def robot() -> Rx60Parallel:
    return Rx60Parallel()


@pytest.fixture(scope="module")
def kin(robot) -> Kinematics:
    return robot.kinematics


def test_ik_round_trip_on_random_reachable_targets(kin, robot):
    """≥ 95 % of FK(random in-limit q) targets solved; mean time well under 10 ms (the bound
    here is loose for busy CI machines: benchmarks/bench_ik.py prints the exact numbers)."""
    rng = np.random.default_rng(2024)
    qs = kin.random_configuration(rng, 200)
    results = [kin.ik(kin.fk(q), seed=robot.home) for q in qs]
    success = np.mean([r.success for r in results])
    mean_time = np.mean([r.seconds for r in results])
    assert success >= 0.95
    assert mean_time < 0.03
    for r, q in zip(results, qs, strict=True):
        if r.success:
            assert kin.within_limits(r.q)
            T, T_goal = kin.fk(r.q), kin.fk(q)
            assert np.linalg.norm(T[:3, 3] - T_goal[:3, 3]) <= 1e-4 + 1e-12
            assert rotation_angle(T[:3, :3], T_goal[:3, :3]) <= 1e-3 + 1e-9


def test_ik_result_unpacks_and_reports_errors(kin, robot):
    q, ok, (dp, dr) = kin.ik(kin.fk(robot.home), seed=robot.home)
    assert ok and dp < 1e-4 and dr < 1e-3
    assert np.allclose(q, robot.home)


def test_ik_prefers_the_seed(kin):
    rng = np.random.default_rng(5)
    qs = kin.random_configuration(rng, 40)
    regular = [q for q in qs if np.linalg.cond(kin.jacobian(q)) < 1e3][:10]  # not singular
    for q in regular:
        seed = kin.clip(q + rng.normal(0, 0.05, 6))
        r = kin.ik(kin.fk(q), seed=seed, position_tolerance=1e-7, orientation_tolerance=1e-7)
        assert r.success and r.attempts == 1
        assert np.abs(r.q - q).max() < 1e-3


def test_ik_wraps_multi_turn_joints_towards_the_seed(kin, robot):
    q = robot.home.copy()
    q[5] = 2.0
    seed = q.copy()
    seed[5] = 2.0 - 2 * np.pi + 0.1  # near the same flange orientation, one turn away
    r = kin.ik(kin.fk(q), seed=seed)
    assert r.success and r.q[5] == pytest.approx(2.0 - 2 * np.pi, abs=1e-3)
    lo, hi = kin.lower, kin.upper
    wrapped = wrap_towards(q, seed, lo, hi)
    assert wrapped[5] == pytest.approx(2.0 - 2 * np.pi) and np.allclose(wrapped[:5], q[:5])
    assert wrap_towards(q, q, lo, hi) == pytest.approx(q)  # nothing to do


def test_ik_tolerances(kin, robot):
    T = kin.fk(robot.home)
    T[:3, 3] += [0.05, 0.05, -0.05]
    loose = kin.ik(T, seed=robot.home, position_tolerance=5e-3, orientation_tolerance=5e-2)
    tight = kin.ik(T, seed=robot.home, position_tolerance=1e-6, orientation_tolerance=1e-5)
    assert loose.success and tight.success
    assert loose.iterations <= tight.iterations
    assert tight.position_error <= 1e-6 and tight.orientation_error <= 1e-5


def test_ik_of_an_unreachable_target_fails_within_limits(kin):
    T = np.eye(4)
    T[:3, 3] = [2.0, 0.0, 0.5]  # beyond the 0.6 m + tool reach
    r = kin.ik(T, max_attempts=5)
    assert not r.success and r.attempts == 5
    assert kin.within_limits(r.q)
    assert r.position_error > 0.5


def test_ik_is_reproducible(kin):
    T = kin.fk(kin.random_configuration(np.random.default_rng(9)))
    a, b = kin.ik(T), kin.ik(T)
    assert np.array_equal(a.q, b.q)


def test_jacobian_matches_finite_differences(kin):
    q = kin.random_configuration(np.random.default_rng(1))
    J = kin.jacobian(q)
    h = 1e-6
    for k in range(kin.nq):
        dq = np.zeros(kin.nq)
        dq[k] = h
        T1, T0 = kin.fk(q + dq), kin.fk(q - dq)
        v = (T1[:3, 3] - T0[:3, 3]) / (2 * h)
        W = (T1[:3, :3] - T0[:3, :3]) / (2 * h) @ kin.fk(q)[:3, :3].T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert np.allclose(J[:3, k], v, atol=1e-5) and np.allclose(J[3:, k], w, atol=1e-5)
    assert kin.jacobian(q, reference="local").shape == (6, 6)


def test_base_pose_moves_fk_and_ik(robot):
    T_wb = np.eye(4)
    T_wb[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T_wb[:3, 3] = [1.0, 2.0, 0.5]
    moved = Kinematics(robot.urdf_path, "tcp", robot.arm_joints, base_pose=T_wb)
    plain = robot.kinematics
    assert np.allclose(moved.fk(robot.home), T_wb @ plain.fk(robot.home))
    r = moved.ik(T_wb @ plain.fk(robot.home), seed=robot.home)
    assert r.success and np.allclose(r.q, robot.home, atol=1e-3)


def test_locked_joints_and_errors_name_the_valid_choices(robot):
    with pytest.raises(UnknownNameError, match="valid: .*tcp"):
        Kinematics(robot.urdf_path, "tool0", robot.arm_joints)
    with pytest.raises(UnknownNameError, match="valid: .*joint1"):
        Kinematics(robot.urdf_path, "tcp", ["joint1", "elbow"])
    with pytest.raises(UnknownNameError, match="jaw_left"):
        Kinematics(robot.urdf_path, "tcp", robot.arm_joints, locked={"jaw": 0.01})
    with pytest.raises(EgaError, match="kinematic order"):
        Kinematics(robot.urdf_path, "tcp", list(reversed(robot.arm_joints)))
    with pytest.raises(EgaError, match="no such file"):
        Kinematics("/nonexistent/robot.urdf")
    with pytest.raises(EgaError, match="expected 6 joint values"):
        robot.kinematics.fk([0.0, 0.0])
    opened = Kinematics(robot.urdf_path, "tcp", robot.arm_joints,
                        locked={"jaw_left": 0.034, "jaw_right": 0.034})
    assert np.allclose(opened.fk(robot.home), robot.kinematics.fk(robot.home))
    assert opened.nq == 6


def test_options_are_used(kin, robot):
    T = kin.fk(kin.random_configuration(np.random.default_rng(11)))
    one = kin.ik(T, seed=robot.home, options=IKOptions(max_attempts=1, max_iterations=3))
    assert one.attempts == 1 and one.iterations <= 3
