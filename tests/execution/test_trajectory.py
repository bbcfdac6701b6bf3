"""Time-parameterisation within joint speed limits, and straight Cartesian paths."""

from __future__ import annotations

import numpy as np
import pytest

from ega.robot.trajectory import (
    MotionLimits,
    cartesian_path,
    peak_speeds,
    time_parameterise,
)


def test_peak_speeds_stay_within_the_allowed_fraction(rx60):
    rng = np.random.default_rng(0)
    kin = rx60.kinematics
    limits = MotionLimits(speed_fraction=0.5)
    for _ in range(10):
        Q = kin.random_configuration(rng, 4)
        path = time_parameterise(Q, rx60.joint_speeds, limits)
        assert np.all(peak_speeds(path) <= 0.5 * rx60.joint_speeds * 1.01)
        ends = path.sample(np.array([0.0, path.duration]))
        assert np.allclose(ends, Q[[0, -1]])


def test_quintic_ramp_starts_and_ends_at_rest(rx60):
    Q = np.vstack([rx60.home, rx60.home + 0.5])
    path = time_parameterise(Q, rx60.joint_speeds)
    dt = 1e-3
    q = path.sample(np.array([0.0, dt, path.duration - dt, path.duration]))
    assert np.abs(q[1] - q[0]).max() / dt < 1e-3
    assert np.abs(q[3] - q[2]).max() / dt < 1e-3


def test_a_single_waypoint_is_a_short_hold(rx60):
    path = time_parameterise(rx60.home[None], rx60.joint_speeds)
    assert path.duration == pytest.approx(MotionLimits().min_duration)
    assert np.allclose(path.sample(np.array([0.05])), rx60.home)


def test_speeds_must_be_positive():
    with pytest.raises(ValueError, match="positive"):
        time_parameterise(np.zeros((2, 2)), np.array([1.0, 0.0]))


def test_cartesian_path_is_a_straight_line(rx60):
    kin = rx60.kinematics
    T0 = kin.fk(rx60.home)
    T1 = T0.copy()
    T1[:3, 3] += T0[:3, 2] * 0.1  # 10 cm along Z_TCP
    Q = cartesian_path(kin, rx60.home, T1)
    assert Q is not None and len(Q) >= 10
    P = np.array([kin.fk(q)[:3, 3] for q in Q])
    d = P - T0[:3, 3]
    off_line = d - np.outer(d @ T0[:3, 2], T0[:3, 2])
    assert np.abs(off_line).max() < 1e-3
    assert np.allclose(P[-1], T1[:3, 3], atol=1e-3)


def test_cartesian_path_out_of_reach_is_none(rx60):
    T = rx60.kinematics.fk(rx60.home)
    T[:3, 3] = [3.0, 0.0, 0.3]
    assert cartesian_path(rx60.kinematics, rx60.home, T) is None
