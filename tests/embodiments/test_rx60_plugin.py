"""The rx60_parallel plugin: registration, the Embodiment interface, realise(), workspace."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from ega.embodiments.rx60_parallel import Rx60Parallel
from ega.geometry.oppositions import OPEN, elementary_grasps
from ega.geometry.params import EgaParams
from ega.geometry.plane import CommonPlanes
from ega.plugins.manager import PluginManager
from ega.specs import Embodiment


@pytest.fixture(scope="module")
def robot() -> Rx60Parallel:
    return Rx60Parallel()


def test_registered_through_the_entry_point_group():
    manager = PluginManager()
    manager.load_entry_points(builtin_only=True)
    assert "rx60_parallel" in manager.embodiments.names()
    spec = manager.embodiments.get("rx60_parallel")
    assert spec.metadata["max_aperture"] == pytest.approx(0.068)
    assert spec.metadata["ega_types"] == [1, 2, 3, 4]
    robot = spec.factory()
    assert isinstance(robot, Embodiment) and robot.name == "rx60_parallel"


def test_importing_the_plugin_does_not_import_pinocchio_or_mujoco():
    code = ("import sys, ega.embodiments.rx60_parallel as p; p.Rx60Parallel(); "
            "print(sorted(m for m in ('pinocchio', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_capabilities_and_attributes(robot):
    c = robot.capabilities
    assert c.ega_types == frozenset({1, 2, 3, 4}) and c.symmetric
    assert c.max_aperture == pytest.approx(0.068)
    assert 0 < c.pinch_aperture < c.max_aperture
    assert c.grasp_depth == pytest.approx(0.020) and c.approach_distance > 0
    assert robot.urdf_path.is_file() and robot.mjcf_path.is_file()
    assert robot.home.shape == (6,) and robot.joint_limits.shape == (6, 2)
    lo, hi = robot.joint_limits.T
    assert np.all((robot.home >= lo) & (robot.home <= hi))
    assert robot.base_pose.shape == (4, 4) and robot.workspace.shape == (2, 3)
    assert robot.kinematics is robot.kinematics  # built once


def _planes(n: int, rng: np.random.Generator) -> tuple[CommonPlanes, np.ndarray]:
    """Random parent pairs lying in random planes, facing a camera above."""
    normal = rng.normal(size=(n, 3))
    normal[:, 2] = np.abs(normal[:, 2]) + 0.2
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    a = np.cross(normal, rng.normal(size=(n, 3)))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(normal, a)
    d_p = rng.uniform(0.01, 0.1, n)  # some wider than the 68 mm opening
    centre = rng.uniform([0.3, -0.2, 0.0], [0.55, 0.2, 0.2], (n, 3))
    Xi, Xj = centre - 0.5 * d_p[:, None] * a, centre + 0.5 * d_p[:, None] * a
    theta_i = b + rng.normal(0, 0.1, (n, 3)) * 0
    theta_j = b.copy()
    X = np.concatenate([Xi, Xj])
    planes = CommonPlanes(i=np.arange(n), j=np.arange(n) + n, pair_index=np.arange(n),
                          point=centre, normal=normal, direction=a, distance=d_p,
                          theta_i=theta_i, theta_j=theta_j)
    return planes, X


def test_realise_gives_right_handed_orthonormal_frames_for_every_ega(robot):
    rng = np.random.default_rng(0)
    planes, X = _planes(40, rng)
    core = elementary_grasps(planes, X, np.zeros((40, 2), np.int64), EgaParams(max_aperture=1.0))
    grasps = robot.realise(core)
    assert set(np.unique(grasps.ega)) == {1, 2, 3, 4}
    R = grasps.tcp[:, :3, :3]
    assert np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(np.cross(R[:, :, 2], R[:, :, 0]), R[:, :, 1], atol=1e-9)  # Y = Z × X
    assert np.all((grasps.aperture >= 0) & (grasps.aperture <= 0.068))
    # one grasp per opposition, the pose unchanged, the source pointing back
    assert len(np.unique(grasps.source)) == len(grasps)
    assert np.allclose(grasps.tcp, core.tcp[grasps.source])
    assert np.all(grasps.ega == core.ega[grasps.source])
    # EGA 1/2 wider than the hand are dropped, pinches are all kept
    wide = np.isin(core.ega, (1, 2)) & (core.parent_distance > 0.068)
    assert wide.any()
    assert set(grasps.source) == set(np.flatnonzero(~wide))
    assert np.all(grasps.aperture[grasps.sense == OPEN] == 0)


def test_realise_keeps_only_supported_types_and_handles_empty(robot):
    assert len(robot.realise(elementary_grasps(*_planes(0, np.random.default_rng(1)),
                                               np.zeros((0, 2), np.int64), EgaParams()))) == 0
    planes, X = _planes(10, np.random.default_rng(2))
    core = elementary_grasps(planes, X, np.zeros((10, 2), np.int64), EgaParams())
    pinch_only = Rx60Parallel(capabilities=Rx60Parallel().capabilities.__class__(
        ega_types=frozenset({3, 4}), max_aperture=0.068, pinch_aperture=0.03,
        grasp_depth=0.02, approach_distance=0.1))
    assert set(np.unique(pinch_only.realise(core).ega)) <= {3, 4}


def test_top_down_grasps_reach_the_whole_workspace(robot):
    kin = robot.kinematics
    lo, hi = robot.workspace
    failures = []
    for x in np.linspace(lo[0], hi[0], 4):
        for y in np.linspace(lo[1], hi[1], 3):
            for z in (lo[2], hi[2]):
                for yaw in (0.0, np.pi / 2):
                    c, s = np.cos(yaw), np.sin(yaw)
                    T = np.eye(4)
                    T[:3, :3] = np.array([[c, s, 0], [s, -c, 0], [0, 0, -1]]).T
                    T[:3, 3] = robot.base_pose[:3, 3] + [x, y, z]
                    if not kin.ik(T, seed=robot.home).success:
                        failures.append((x, y, z, yaw))
    assert failures == []
