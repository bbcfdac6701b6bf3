"""The armar3 plugin: registration, capabilities, realise() in both orientations, IK, world."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from ega.embodiments.armar3_hand import Armar3Hand
from ega.geometry.oppositions import elementary_grasps
from ega.geometry.params import EgaParams
from ega.geometry.plane import CommonPlanes
from ega.plugins.manager import PluginManager
from ega.specs import Embodiment

from .rx60_helpers import rotation_angle


@pytest.fixture(scope="module")
def robot() -> Armar3Hand:
    return Armar3Hand()


def _planes(n: int, rng: np.random.Generator) -> tuple[CommonPlanes, np.ndarray]:
    """Random parent pairs 10–100 mm apart in random planes facing a camera above."""
    normal = rng.normal(size=(n, 3))
    normal[:, 2] = np.abs(normal[:, 2]) + 0.2
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    a = np.cross(normal, rng.normal(size=(n, 3)))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(normal, a)
    d_p = rng.uniform(0.01, 0.1, n)
    centre = rng.uniform([0.4, -0.4, 0.85], [0.58, -0.1, 1.05], (n, 3))
    X = np.concatenate([centre - 0.5 * d_p[:, None] * a, centre + 0.5 * d_p[:, None] * a])
    planes = CommonPlanes(i=np.arange(n), j=np.arange(n) + n, pair_index=np.arange(n),
                          point=centre, normal=normal, direction=a, distance=d_p,
                          theta_i=b, theta_j=b.copy())
    return planes, X


def test_registered_through_the_entry_point_group():
    manager = PluginManager()
    manager.load_entry_points(builtin_only=True)
    spec = manager.embodiments.get("armar3")
    assert spec.metadata["ega_types"] == [1, 3, 4] and spec.metadata["dof"] == 7
    assert spec.metadata["symmetric"] is False
    bot = spec.factory()
    assert isinstance(bot, Embodiment) and bot.name == "armar3"


def test_importing_the_plugin_does_not_import_pinocchio_or_mujoco():
    code = ("import sys, ega.embodiments.armar3_hand as p; p.Armar3Hand(); "
            "print(sorted(m for m in ('pinocchio', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_capabilities(robot):
    c = robot.capabilities
    assert c.ega_types == frozenset({1, 3, 4}) and not c.symmetric
    assert c.max_aperture == pytest.approx(0.09) and c.pinch_aperture == pytest.approx(0.04)
    assert c.grasp_depth == pytest.approx(0.011, abs=0.001)
    assert c.approach_distance == pytest.approx(0.06)
    lo, hi = robot.joint_limits.T
    assert np.all((robot.home > lo) & (robot.home < hi))
    assert np.all((robot.rest > lo) & (robot.rest < hi))


def test_realise_both_orientations_no_ega2_right_handed(robot):
    rng = np.random.default_rng(0)
    planes, X = _planes(40, rng)
    core = elementary_grasps(planes, X, np.zeros((40, 2), np.int64), EgaParams(max_aperture=1.0))
    grasps = robot.realise(core)
    assert set(np.unique(grasps.ega)) == {1, 3, 4}  # no EGA 2
    R = grasps.tcp[:, :3, :3]
    assert np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(np.cross(R[:, :, 2], R[:, :, 0]), R[:, :, 1], atol=1e-9)
    # two per kept opposition: unchanged, then rotated 180° about Z_TCP
    first, second = grasps.tcp[0::2], grasps.tcp[1::2]
    assert np.array_equal(grasps.source[0::2], grasps.source[1::2])
    assert np.allclose(first, core.tcp[grasps.source[0::2]])
    assert np.allclose(second[:, :3, 0], -first[:, :3, 0])
    assert np.allclose(second[:, :3, 1], -first[:, :3, 1])
    assert np.allclose(second[:, :3, 2:], first[:, :3, 2:])  # same Z_TCP and P_TCP
    assert np.all(grasps.ega == core.ega[grasps.source])
    kept = (core.ega != 2) & ((core.ega != 1) | (core.parent_distance <= 0.09))
    assert set(grasps.source) == set(np.flatnonzero(kept))
    assert np.all((grasps.aperture >= robot.hand.closed_aperture)
                  & (grasps.aperture <= robot.capabilities.max_aperture))
    assert len(robot.realise(core.take(np.zeros(0, np.int64)))) == 0


def test_ik_round_trip_on_random_reachable_targets(robot):
    kin = robot.kinematics
    qs = kin.random_configuration(np.random.default_rng(2024), 200)
    results = [kin.ik(kin.fk(q), seed=robot.home) for q in qs]
    assert np.mean([r.success for r in results]) >= 0.95
    assert np.mean([r.seconds for r in results]) < 0.03
    for r, q in zip(results, qs, strict=True):
        if r.success:
            assert kin.within_limits(r.q)
            T, T_goal = kin.fk(r.q), kin.fk(q)
            assert np.linalg.norm(T[:3, 3] - T_goal[:3, 3]) <= 1e-4 + 1e-12
            assert rotation_angle(T[:3, :3], T_goal[:3, :3]) <= 1e-3 + 1e-9


def test_ik_redundancy_is_resolved_towards_the_rest_posture(robot):
    kin = robot.kinematics
    rng = np.random.default_rng(8)
    qs = kin.clip(robot.rest + rng.normal(0.0, 0.4, (30, 7)))
    better = 0
    for q in qs:
        T = kin.fk(q)
        plain = kin.ik(T, seed=q, posture=False)  # stays where it started
        drawn = kin.ik(T, seed=q)
        assert plain.success and drawn.success
        assert np.allclose(kin.fk(drawn.q), T, atol=2e-4)
        assert kin.posture_cost(drawn.q) <= kin.posture_cost(plain.q) + 1e-6
        better += kin.posture_cost(drawn.q) < kin.posture_cost(plain.q) - 1e-3
    assert better >= 20  # the null space moved most solutions towards rest


def test_kinematics_at_an_aperture_preshapes_the_collision_hand(robot):
    wide, narrow = robot.kinematics_at(0.09), robot.kinematics_at(0.02)
    assert robot.kinematics_at(0.0904) is wide  # cached per mm
    q = robot.home
    assert np.allclose(wide.fk(q), narrow.fk(q)) and np.allclose(wide.fk(q), robot.kinematics.fk(q))

    def tip(k):
        return k.frame_pose(q, "thumb_tip")[:3, 3] - k.frame_pose(q, "index_tip")[:3, 3]

    assert np.linalg.norm(tip(wide)) > np.linalg.norm(tip(narrow)) + 0.05


def _top_down(p, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]]).T
    T[:3, 3] = p
    return T


def test_top_down_grasps_on_the_counter_reach_in_one_of_the_two_orientations(robot):
    """A thumb-against-fingers hand on a 7-DOF arm with ±30° wrists reaches a top-down grasp
    in only part of the yaw circle; offering both orientations covers most of it."""
    kin = robot.kinematics
    lo, hi = robot.workspace
    hits = total = 0
    for x in np.linspace(lo[0], hi[0], 3):
        for y in np.linspace(lo[1], hi[1], 3):
            for yaw in np.radians(np.arange(0, 180, 30)):
                p = (x, y, lo[2] + 0.08)
                ok = [kin.ik(_top_down(p, a), seed=robot.home, max_attempts=10).success
                      for a in (yaw, yaw + np.pi)]
                hits += any(ok)
                total += 1
    assert hits / total >= 0.6


def test_counter_rig_and_drop_pose(robot):
    from ega.embodiments.armar3_hand import sim

    t = robot.counter()
    assert t.height == pytest.approx(0.85) and t.center[0] - t.size[0] / 2 > 0.34  # platform
    assert {s.size for s in robot.surfaces()} >= {(0.60, 1.20, 0.03)}
    rig = sim.head_rig(robot)
    assert rig.position[2] > 1.5 and rig.baseline == pytest.approx(0.09)
    left, _ = rig.camera_poses()
    ws_centre = robot.workspace.mean(axis=0)
    ray = ws_centre - left[:3, 3]
    assert left[:3, 2] @ ray / np.linalg.norm(ray) > 0.99  # looks at the workspace
    assert robot.kinematics.ik(sim.drop_tcp(robot), seed=robot.home).success
    assert np.all(sim.drop_zone(robot)[0] < sim.drop_zone(robot)[1])
