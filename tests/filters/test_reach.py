"""ega.robot.reach: sampled reach as IK restarts (fast "unreachable", restarts that converge)."""

from __future__ import annotations

import numpy as np
import pytest

from ega.embodiments.armar3_hand import Armar3Hand
from ega.embodiments.rx60_parallel import Rx60Parallel
from ega.errors import UnknownNameError
from ega.robot.kinematics import Kinematics
from ega.robot.reach import ReachSamples, reach_samples


def _angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(Ra.T @ Rb) - 1.0) / 2.0, -1.0, 1.0)))


@pytest.fixture(scope="module")
def rx60() -> Rx60Parallel:
    return Rx60Parallel()


@pytest.fixture(scope="module")
def armar() -> Armar3Hand:
    return Armar3Hand()


def test_near_gives_samples_close_in_position_and_orientation_best_first(rx60):
    kin = rx60.kinematics
    samples = ReachSamples(kin, n=5000, seed=1)
    assert len(samples) == 5000
    T = kin.fk(kin.random_configuration(np.random.default_rng(3)))
    near = samples.near(T, k=8, radius=0.15, angle=0.9)
    assert 1 <= len(near) <= 8
    scores = []
    for q in near:
        S = kin.fk(q)
        d, a = np.linalg.norm(S[:3, 3] - T[:3, 3]), _angle(S[:3, :3], T[:3, :3])
        assert d <= 0.15 and a <= 0.9
        scores.append(d / 0.15 + a / 0.9)
    assert scores == sorted(scores)
    far = T.copy()
    far[:3, 3] += [5.0, 0.0, 0.0]  # 5 m away: nothing the arm reaches is near
    assert len(samples.near(far, k=8)) == 0


def test_one_chain_shares_its_samples_another_does_not(rx60, armar):
    a = reach_samples(armar.kinematics_at(0.02))
    assert reach_samples(armar.kinematics_at(0.08)) is a  # same arm, other hand opening
    kin = rx60.kinematics
    shifted = kin.base_pose.copy()
    shifted[0, 3] += 0.3  # the same arm standing 30 cm further along x
    other = Kinematics(kin.urdf_path, kin.tcp_frame, kin.arm_joints, base_pose=shifted)
    assert reach_samples(other) is not reach_samples(kin)


def test_sampled_restarts_find_as_many_solutions_with_fewer_descents(armar):
    """On ARMAR-III's 7-DOF arm from its home seed: reachable targets (FK of random
    configurations) and targets moved out of reach. Sampled restarts (4 starts at most) solve at
    least as many reachable targets as 6 random starts and give up on an unreachable one after
    the seed alone."""
    kin = armar.kinematics
    rng = np.random.default_rng(11)
    targets = [kin.fk(q) for q in kin.random_configuration(rng, 30)]
    random = [kin.ik(T, seed=armar.home, max_attempts=6, posture=False) for T in targets]
    sampled = [kin.ik(T, seed=armar.home, max_attempts=4, restarts="sampled", posture=False)
               for T in targets]
    n_random, n_sampled = sum(r.success for r in random), sum(r.success for r in sampled)
    assert n_sampled >= n_random and n_sampled >= 27
    for r, T in zip(sampled, targets, strict=True):
        if r.success:
            S = kin.fk(r.q)
            assert np.linalg.norm(S[:3, 3] - T[:3, 3]) <= 1e-4 + 1e-12
    assert sum(r.attempts for r in sampled) < sum(r.attempts for r in random)
    out = targets[0].copy()
    out[:3, 3] += [2.0, 0.0, 0.0]
    gone = kin.ik(out, seed=armar.home, max_attempts=6, restarts="sampled")
    assert not gone.success and gone.attempts == 1


def test_unknown_restarts_is_a_one_line_error(rx60):
    kin = rx60.kinematics
    with pytest.raises(UnknownNameError, match="sampled"):
        kin.ik(kin.fk(rx60.home), restarts="nearby")
