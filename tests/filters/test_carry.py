"""The carry's planning world: the held object's outline, its cells taken out of the world, the
object hanging from the hand, and a path around what it would hit (on the RX60)."""

from __future__ import annotations

import numpy as np
import pytest

from ega.plugins.manager import get_plugin_manager
from ega.robot.carry import (
    DROP_AIM_MAX,
    HELD_LIFT,
    CarryScene,
    aimed_at,
    held_outline,
    path_free,
    plan_carry,
    tilt_within,
    without_held,
)
from ega.robot.collision import FLOOR, CollisionWorld
from ega.robot.kinematics import Kinematics
from ega.robot.planning import PlannerOptions


@pytest.fixture(scope="module")
def robot():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


@pytest.fixture(scope="module")
def kin(robot):
    return Kinematics(robot.urdf_path, "tcp", robot.arm_joints, robot.base_pose)


def down(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (x, y, z)
    return T


def box_top_contours(cx: float, cy: float, top: float, half: float = 0.03) -> np.ndarray:
    """Points along the four top edges of a box (what the grasp's contours are)."""
    s = np.linspace(-half, half, 13)
    edges = [np.column_stack([s, np.full_like(s, v)]) for v in (-half, half)]
    edges += [np.column_stack([np.full_like(s, v), s]) for v in (-half, half)]
    xy = np.vstack(edges) + (cx, cy)
    return np.column_stack([xy, np.full(len(xy), top)])


def grid(lo, hi, step=0.01) -> np.ndarray:
    axes = [np.arange(a, b + 1e-9, step) for a, b in zip(lo, hi, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def test_the_outline_spans_the_contours_down_to_the_support():
    outline = held_outline(box_top_contours(0.4, 0.0, 0.12), support=0.0)
    assert outline[:, 2].max() == pytest.approx(0.12)
    assert outline[:, 2].min() == pytest.approx(HELD_LIFT)
    assert outline[:, 0].min() < 0.4 - 0.03 and outline[:, 0].max() > 0.4 + 0.03
    assert len(held_outline(np.zeros((0, 3)), support=0.0)) == 0
    assert len(held_outline(box_top_contours(0.4, 0.0, 0.12), support=-np.inf)) == 0


def test_the_held_objects_own_cells_leave_the_world_and_its_neighbours_stay():
    outline = held_outline(box_top_contours(0.4, 0.0, 0.12), support=0.0)
    own = grid((0.38, -0.02, 0.02), (0.42, 0.02, 0.11))
    neighbour = grid((0.50, -0.02, 0.02), (0.54, 0.02, 0.11))
    kept = without_held(np.vstack([own, neighbour]), outline)
    assert len(kept) == len(neighbour)
    assert np.allclose(np.sort(kept, axis=0), np.sort(neighbour, axis=0))


def test_a_free_hand_carrying_an_object_collides_where_the_object_hits(robot, kin):
    # the hand 12 cm above a table-like slab of cells: free; an object hanging 15 cm from the
    # hand goes into it
    T = down(0.45, 0.0, 0.20)
    q = kin.ik(T, seed=robot.home, max_attempts=6).q
    cells = grid((0.40, -0.05, 0.06), (0.50, 0.05, 0.08))
    empty = CollisionWorld(kin, [FLOOR], cells, 0.01, robot.home)
    assert not empty.in_collision(q)
    hanging = np.array([[x, y, z] for x in (-0.03, 0.03) for y in (-0.03, 0.03)
                        for z in (0.0, 0.15)])  # TCP frame: Z_TCP points down
    held = CollisionWorld(kin, [FLOOR], cells, 0.01, robot.home, held=hanging)
    assert held.in_collision(q)


def test_the_carry_goes_around_a_neighbour_the_straight_line_drags_the_object_through(
        robot, kin):
    start = kin.ik(down(0.42, -0.15, 0.22), seed=robot.home, max_attempts=6).q
    goal = kin.ik(down(0.42, 0.15, 0.22), seed=start, max_attempts=6).q
    wall = grid((0.38, -0.03, 0.0), (0.46, 0.03, 0.12))  # a neighbour between them
    grasp = down(0.42, -0.15, 0.12)  # the object was grasped 10 cm lower
    outline = held_outline(box_top_contours(0.42, -0.15, 0.10, half=0.025), support=0.0)
    scene = CarryScene(lambda a: kin, [FLOOR], wall, 0.01, outline, grasp)
    world = scene.world(0.05, grasped_at=robot.home, start=start)
    straight = start + (goal - start) * np.linspace(0, 1, 20)[:, None]
    assert path_free(CollisionWorld(kin, [FLOOR], wall, 0.01, robot.home), straight)  # hand only
    assert not path_free(world, straight)  # the object under it hits the neighbour
    path = plan_carry(world, start, [goal], options=PlannerOptions(timeout=3.0,
                                                                   resolution=0.002))
    assert path is not None
    assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
    assert path_free(world, path, step=0.01)
    upright = tilt_within(kin, kin.fk(start)[:3, 2], np.radians(20.0) + 1e-6)
    assert all(upright(q) for q in path)


def test_pairs_touching_where_the_carry_starts_are_ignored_and_the_rest_still_count(robot, kin):
    rng = np.random.default_rng(0)
    folded = next(q for q in (kin.random_configuration(rng) for _ in range(2000))
                  if kin.self_collision(q))
    alone = CollisionWorld(kin, [], reference=robot.home)
    assert alone.in_collision(folded)
    alone.ignore_self_contacts(folded)
    assert not alone.in_collision(folded)
    at_hand = kin.fk(folded)[:3, 3]
    seen = CollisionWorld(kin, [], points=[at_hand], cube=0.01, reference=robot.home)
    seen.ignore_self_contacts(folded)
    assert seen.in_collision(folded)  # what it sees still counts


def test_cells_the_robot_touches_are_taken_off(robot, kin):
    from ega.robot.collision import off_robot

    q = kin.ik(down(0.45, 0.0, 0.20), seed=robot.home, max_attempts=6).q
    tcp = kin.fk(q)[:3, 3]
    at_hand = tcp + np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.02]])
    far = np.array([[0.45, 0.3, 0.05], [0.2, -0.3, 0.05]])
    kept = off_robot(kin, np.vstack([at_hand, far]), q, 0.005)
    assert np.allclose(np.sort(kept, axis=0), np.sort(far, axis=0))


def test_the_drop_is_aimed_at_the_held_objects_centre_not_the_tcp():
    """A pot held by its rim hangs beside the hand: the drop pose moves so that its centre,
    not the TCP, lies over the drop point, by at most DROP_AIM_MAX."""
    drop = down(0.4, -0.5, 1.05)
    near = np.array([0.03, 0.04, -0.1])  # in the TCP frame (Z down: y and z flip in the world)
    T = aimed_at(drop, near)
    centre = T[:3, :3] @ near + T[:3, 3]
    np.testing.assert_allclose(centre[:2], drop[:2, 3], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], drop[:3, :3])
    assert T[2, 3] == drop[2, 3]
    far = aimed_at(drop, np.array([0.2, 0.0, -0.1]))
    assert np.linalg.norm(far[:2, 3] - drop[:2, 3]) == pytest.approx(DROP_AIM_MAX)
    assert far[0, 3] < drop[0, 3]  # towards the side the hand is on
    np.testing.assert_allclose(aimed_at(drop, None), drop)


def test_the_held_centre_comes_from_the_outline_in_the_tcp_frame(kin):
    grasp = down(0.5, 0.0, 0.2)
    rim = np.array([[0.55, -0.05, 0.2], [0.65, 0.05, 0.2], [0.55, 0.05, 0.2], [0.65, -0.05, 0.2]])
    outline = held_outline(rim, support=0.0)
    scene = CarryScene(lambda a: kin, (FLOOR,), np.zeros((0, 3)), 0.005, outline, grasp)
    c = scene.held_centre()
    # the rim's middle is 0.1 m along +x of the TCP and the object reaches down to the floor
    np.testing.assert_allclose(c[:2], [0.1, 0.0], atol=1e-9)
    assert c[2] == pytest.approx((0.2 - HELD_LIFT) / 2, abs=1e-9)
    empty = CarryScene(lambda a: kin, (FLOOR,), np.zeros((0, 3)), 0.005, np.zeros((0, 3)), grasp)
    assert empty.held_centre() is None
