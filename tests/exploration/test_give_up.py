"""A run neither repeats a failed grasp nor keeps trying a place where several attempts
failed: ARMAR-III pinched a pot's rim all round, 26 of one round's 30 attempts slipping."""

from __future__ import annotations

import numpy as np

from ega.behaviour.exploration import RunConfig
from ega.behaviour.loop import given_up as _given_up
from ega.behaviour.loop import similar_to as _similar_to
from ega.geometry.oppositions import Oppositions


def grasps_at(points, ega=1) -> Oppositions:
    n = len(points)
    tcp = np.tile(np.diag([1.0, -1.0, -1.0, 1.0]), (n, 1, 1))
    tcp[:, :3, 3] = points
    return Oppositions(tcp=tcp, aperture=np.full(n, 0.05), sense=np.ones(n, np.int8),
                       ega=np.full(n, ega, np.int8), parents=np.zeros((n, 2), np.int64),
                       contours=np.zeros((n, 2), np.int64), normal=np.tile([0, 0, 1.0], (n, 1)),
                       parent_distance=np.full(n, 0.03), source=np.arange(n))


def test_three_failures_around_a_place_give_it_up_for_every_type_and_direction():
    failed = grasps_at([[0.50, 0.00, 0.1], [0.52, 0.01, 0.1], [0.49, -0.02, 0.1]])
    tried = [(3, T) for T in failed.tcp]  # EGA 3 pinches around a rim
    new = grasps_at([[0.51, 0.0, 0.1], [0.60, 0.0, 0.1], [0.505, 0.0, 0.12]], ega=1)
    cfg = RunConfig(embodiment="x")
    assert _given_up(new, tried, cfg.give_up_radius, cfg.give_up_after).tolist() == [
        True, False, True]
    assert not _given_up(new, tried[:2], cfg.give_up_radius, cfg.give_up_after).any()
    assert not _given_up(new, tried, cfg.give_up_radius, 0).any()  # 0: never give up
    # the repeat rule alone lets the same place through with another type
    assert not _similar_to(new, tried, cfg.repeat_distance, cfg.repeat_angle).any()


def test_a_grasp_that_collided_is_not_retried_a_little_further_on():
    """After a collision the same grasp 2 cm along is refused (the planning world was wrong
    there); after another failure only within 1 cm; another direction is still allowed."""
    cfg = RunConfig(embodiment="x")
    failed = grasps_at([[0.40, 0.04, 0.03]])
    again = grasps_at([[0.414, 0.054, 0.03], [0.40, 0.045, 0.03], [0.45, 0.04, 0.03]])
    assert _similar_to(again, [(1, failed.tcp[0])], cfg.repeat_distance_after_collision,
                       cfg.repeat_angle).tolist() == [True, True, False]
    assert _similar_to(again, [(1, failed.tcp[0])], cfg.repeat_distance,
                       cfg.repeat_angle).tolist() == [False, True, False]
    tilted = again.tcp.copy()
    c, s = np.cos(0.5), np.sin(0.5)  # approach tilted by ~29°
    tilted[:, :3, :3] = tilted[:, :3, :3] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    other = Oppositions(**{**again.__dict__, "tcp": tilted})
    assert not _similar_to(other, [(1, failed.tcp[0])], cfg.repeat_distance_after_collision,
                           cfg.repeat_angle).any()
