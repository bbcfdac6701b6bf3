"""Collision world, planner and the four filters on the RX60 (any URDF arm would do)."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from ega.geometry.oppositions import CLOSE, Oppositions
from ega.plugins.manager import get_plugin_manager
from ega.robot.collision import FLOOR, CollisionWorld
from ega.robot.filters import (
    ACCEPTED,
    NOT_EVALUATED,
    OUTSIDE_ROI,
    TOOL_COLLISION,
    UNREACHABLE,
    FilterParams,
    GraspFilter,
    approach_pose,
)
from ega.robot.kinematics import Kinematics
from ega.robot.planning import PlannerOptions, plan_path


@pytest.fixture(scope="module")
def robot():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


@pytest.fixture(scope="module")
def kin_at(robot):
    cache: dict[float, Kinematics] = {}

    def make(d: float) -> Kinematics:
        if d not in cache:
            cache[d] = Kinematics(robot.urdf_path, "tcp", robot.arm_joints, robot.base_pose)
        return cache[d]
    return make


def down_grasp(x: float, y: float, z: float, aperture: float = 0.03) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # Z_TCP straight down
    T[:3, 3] = (x, y, z)
    return T


def grasps_of(tcps: list[np.ndarray], aperture: float = 0.03) -> Oppositions:
    n = len(tcps)
    return Oppositions(tcp=np.array(tcps), aperture=np.full(n, aperture),
                       sense=np.full(n, CLOSE, np.int8), ega=np.full(n, 1, np.int8),
                       parents=np.zeros((n, 2), np.int64), contours=np.zeros((n, 2), np.int64),
                       normal=np.tile([0, 0, 1.0], (n, 1)), parent_distance=np.full(n, 0.02),
                       source=np.arange(n))


def test_base_on_the_floor_is_not_a_collision_but_the_hand_in_the_floor_is(robot, kin_at):
    world = CollisionWorld(kin_at(0.03), [FLOOR], reference=robot.home)
    assert not world.in_collision(robot.home)
    kin = kin_at(0.03)
    low = kin.ik(down_grasp(0.45, 0.0, 0.0), seed=robot.home)  # TCP at the floor: fingers in it
    assert low.success
    assert world.tool_in_collision(low.q) and world.in_collision(low.q)


def test_primitive_cubes_block_the_tool(robot, kin_at):
    kin = kin_at(0.03)
    q = kin.ik(down_grasp(0.45, 0.0, 0.10), seed=robot.home).q
    tcp = kin.fk(q)[:3, 3]
    empty = CollisionWorld(kin, [FLOOR], reference=robot.home)
    cloud = CollisionWorld(kin, [FLOOR], points=[tcp + [0, 0, 0.03]], reference=robot.home)
    assert not empty.tool_in_collision(q) and cloud.tool_in_collision(q)
    # another hand opening reuses the cells: same tree, same verdicts, no search for robot cells
    again = CollisionWorld(kin, [FLOOR], points=np.zeros((0, 3)), reference=robot.home,
                           like=cloud)
    assert again.tree is cloud.tree and len(again.kept_cells) == 1
    assert again.tool_in_collision(q) and not again.tool_in_collision(robot.home)


def test_the_tool_is_placed_from_the_tcp_pose_alone(robot, kin_at):
    """The filter checks the hand before IK: its geometry placed from T_world_tcp must be where
    Pinocchio puts it at the configuration, and the verdicts must agree."""
    kin = kin_at(0.03)
    T0 = kin.fk(robot.home)
    cells = [T0[:3, 3] + [0.0, 0.0, -0.05], [0.45, 0.0, 0.08]]
    world = CollisionWorld(kin, [FLOOR], points=cells, cube=0.01, reference=robot.home)
    rng = np.random.default_rng(4)
    data, gdata = kin.model.createData(), pin.GeometryData(world.geometry)
    for k in range(len(world.geometry.collisionPairs)):  # the tool/surface pairs only
        if not world._tool.activeCollisionPairs[k]:
            gdata.deactivateCollisionPair(k)
    verdicts = set()
    for q in [robot.home] + list(kin.random_configuration(rng, 20)):
        at_pose = world.tool_in_collision_at(kin.fk(q))
        # independently, from the configuration: Pinocchio's placements, coal against the cells
        on_surface = pin.computeCollisions(kin.model, data, world.geometry, gdata, q, True)
        on_cells = any(
            coal.collide(world.geometry.geometryObjects[g].geometry,
                         coal.Transform3s(gdata.oMg[g].rotation, gdata.oMg[g].translation),
                         world.tree, coal.Transform3s(), coal.CollisionRequest(),
                         coal.CollisionResult())
            for g in world.tool_ids)
        for g in world.tool_ids:
            np.testing.assert_allclose(world._tool.oMg[g].homogeneous, gdata.oMg[g].homogeneous,
                                       atol=1e-9)
        assert at_pose == (on_surface or on_cells)
        verdicts.add(at_pose)
    assert verdicts == {True, False}  # the poses tried both hit and miss


def test_cells_just_above_a_surface_are_not_taken_for_the_robot(robot, kin_at):
    # the floor is a geometry of the collision model too; only the robot's own links at home
    # remove cells (a box's bottom centimetre was dropped from the planning world)
    kin = kin_at(0.03)
    low = [0.45, 0.0, 0.005]
    world = CollisionWorld(kin, [FLOOR], points=[low], cube=0.005, reference=robot.home)
    assert len(world.kept_cells) == 1
    T = kin.fk(robot.home)
    in_hand = T[:3, 3] - 0.06 * T[:3, 2]  # inside the gripper body, behind the TCP, at home
    world = CollisionWorld(kin, [FLOOR], points=[low, in_hand], cube=0.005,
                           reference=robot.home)
    assert len(world.kept_cells) == 1


def test_planner_finds_a_valid_path_around_a_wall(robot, kin_at):
    kin = kin_at(0.03)
    wall = np.array([[0.45, y, z] for y in np.linspace(-0.3, 0.3, 30)
                     for z in np.linspace(0.0, 0.3, 14)])
    world = CollisionWorld(kin, [FLOOR], points=wall, reference=robot.home)
    goal = kin.ik(down_grasp(0.56, 0.0, 0.12), seed=robot.home)
    assert goal.success and not world.in_collision(goal.q)
    plan = plan_path(lambda q: not world.in_collision(q), robot.home, goal.q, kin.lower,
                     kin.upper, PlannerOptions(timeout=3.0))
    assert plan.success, plan.reason
    np.testing.assert_allclose(plan.path[0], robot.home)
    np.testing.assert_allclose(plan.path[-1], goal.q)
    pairs = zip(plan.path[:-1], plan.path[1:], strict=True)
    dense = np.concatenate([np.linspace(a, b, 10) for a, b in pairs])
    assert not any(world.in_collision(q) for q in dense)


def test_a_query_plans_the_same_path_whatever_came_before(robot, kin_at):
    """OMPL is seeded before every plan (``PlannerOptions.seed``), so a second run in one
    process plans as the first did; another seed plans otherwise."""
    kin = kin_at(0.03)
    wall = np.array([[0.45, y, z] for y in np.linspace(-0.3, 0.3, 30)
                     for z in np.linspace(0.0, 0.3, 14)])
    world = CollisionWorld(kin, [FLOOR], points=wall, reference=robot.home)
    goal = kin.ik(down_grasp(0.56, 0.0, 0.12), seed=robot.home)
    other = kin.ik(down_grasp(0.50, 0.1, 0.10), seed=robot.home)

    def plan(q_goal, seed=1):
        options = PlannerOptions(timeout=3.0, check_straight_first=False, seed=seed)
        return plan_path(lambda q: not world.in_collision(q), robot.home, q_goal, kin.lower,
                         kin.upper, options).path

    first = plan(goal.q)
    plan(other.q)  # something else planned in between
    np.testing.assert_array_equal(plan(goal.q), first)
    reseeded = plan(goal.q, seed=2)
    assert reseeded.shape != first.shape or not np.allclose(reseeded, first)


def test_filters_in_order_and_stop_at_max_accepted(robot, kin_at):
    tcps = [
        down_grasp(0.45, 0.0, 0.10),      # fine
        down_grasp(0.90, 0.0, 0.10),      # outside the workspace box
        down_grasp(0.45, 0.05, -0.02),    # hand in the floor
        down_grasp(0.40, -0.05, 0.08),    # fine
        down_grasp(0.50, 0.05, 0.12),     # fine, but max_accepted = 2 stops before it
    ]
    grasps = grasps_of(tcps)
    workspace = np.array([[0.3, -0.2, -0.05], [0.55, 0.2, 0.2]])
    filt = GraspFilter(kin_at, workspace, np.zeros((0, 3)), params=FilterParams(max_accepted=2),
                       reference=robot.home)
    result = filt.run(grasps, np.arange(5), robot.home)
    assert result.verdict.tolist() == [ACCEPTED, OUTSIDE_ROI, TOOL_COLLISION, ACCEPTED,
                                       NOT_EVALUATED]
    assert result.accepted == [0, 3]
    assert result.counts["accepted"] == 2 and result.counts["hypotheses"] == 5
    for k in result.accepted:
        kin = kin_at(0.03)
        np.testing.assert_allclose(kin.fk(result.q_grasp[k]), tcps[k], atol=1e-3)
        np.testing.assert_allclose(kin.fk(result.q_approach[k]), approach_pose(tcps[k], 0.10),
                                   atol=1e-3)
        np.testing.assert_allclose(result.paths[k][-1], result.q_approach[k])


def test_unreachable_grasp_is_counted(robot, kin_at):
    workspace = np.array([[-2, -2, -1], [2, 2, 2]])
    filt = GraspFilter(kin_at, workspace, np.zeros((0, 3)), reference=robot.home)
    result = filt.run(grasps_of([down_grasp(1.5, 0.0, 0.1)]), [0], robot.home)
    assert result.verdict.tolist() == [UNREACHABLE]
    # the tool is checked first (its pose is the TCP's, no IK): out of reach *and* in the
    # floor counts as a tool collision, unlike the paper's Table 1 order
    both = filt.run(grasps_of([down_grasp(1.5, 0.0, -0.02)]), [0], robot.home)
    assert both.verdict.tolist() == [TOOL_COLLISION]


def test_a_straight_approach_that_ends_in_self_collision_is_unreachable(robot, kin_at):
    """The executor refuses a path in self-collision; the filter must not accept it first (an
    ARMAR-III arm ended grasps with its upper arm against the torso)."""

    class Hunched(Kinematics):
        """The RX60, in self-collision wherever its TCP is lower than 9 cm."""

        def self_collision(self, q: np.ndarray) -> bool:
            return bool(self.fk(q)[2, 3] < 0.09)

    hunched = Hunched(robot.urdf_path, "tcp", robot.arm_joints, robot.base_pose)
    workspace = np.array([[0.3, -0.2, -0.05], [0.55, 0.2, 0.2]])
    tcps = [down_grasp(0.45, 0.0, 0.10), down_grasp(0.40, -0.05, 0.08)]  # both fine as such
    for kin, expected in ((kin_at, [ACCEPTED, ACCEPTED]),
                          (lambda d: hunched, [ACCEPTED, UNREACHABLE])):
        filt = GraspFilter(kin, workspace, np.zeros((0, 3)), reference=robot.home)
        assert filt.run(grasps_of(tcps), np.arange(2), robot.home).verdict.tolist() == expected
