"""Each attempt animates the robot: a meshcat animation of every robot geom along the joint
path, the last frame the arm's configuration after the attempt."""

from __future__ import annotations

import numpy as np
import pytest
import umsgpack

from ega.plugins.manager import get_plugin_manager
from ega.viz import RunViewer, SceneRecording
from ega.viz.animation import FPS, joint_frames, robot_animation
from ega.viz.shapes import ROT_Y_TO_Z


@pytest.fixture(scope="module")
def robot():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


def test_joint_frames_are_timed_by_the_largest_joint_move() -> None:
    f = joint_frames([[0.0, 0.0], [1.0, -0.5], [1.0, -0.5]], fps=10, speed=2.0,
                     min_segment=0.3)
    assert len(f) == 1 + 5 + 3  # 0.5 s at 2 rad/s, then the 0.3 s minimum
    np.testing.assert_allclose(f[0], [0, 0])
    np.testing.assert_allclose(f[5], [1.0, -0.5])
    np.testing.assert_allclose(f[-1], [1.0, -0.5])
    assert np.all(np.diff(f[:6, 0]) > 0)
    with pytest.raises(ValueError):
        joint_frames(np.zeros(3))


def unpacked_animation(rec: SceneRecording) -> dict:
    assert rec.root.animation is not None, "no animation recorded"
    return umsgpack.unpackb(rec.root.animation)


def test_an_attempt_with_a_joint_path_animates_every_robot_geom(robot) -> None:
    viewer = RunViewer(robot)
    q0, q1 = np.asarray(robot.home, float), np.asarray(robot.home, float) + 0.4
    viewer.robot(q0)
    viewer.attempt(None, "successful", trajectory=np.array([q0, q1]))
    cmd = unpacked_animation(viewer.recording)
    assert cmd["type"] == "set_animation" and cmd["options"]["clampWhenFinished"]
    vis = viewer.robot_visual
    by_path = {a["path"]: a["clip"] for a in cmd["animations"]}
    assert sorted(by_path) == sorted(f"/ega/robot/{v.name}" for v in vis.visuals)
    start, end = vis.geom_poses(q0), vis.geom_poses(q1)
    n_frames = len(joint_frames([q0, q1]))
    assert n_frames > 5
    for v, T0, T1 in zip(vis.visuals, start, end, strict=True):
        clip = by_path[f"/ega/robot/{v.name}"]
        assert clip["fps"] == FPS
        pos = {t["name"]: t["keys"] for t in clip["tracks"]}[".position"]
        assert [k["time"] for k in pos] == list(range(n_frames))
        if v.kind == "cylinder":
            T0, T1 = T0 @ ROT_Y_TO_Z, T1 @ ROT_Y_TO_Z
        np.testing.assert_allclose(pos[0]["value"], T0[:3, 3], atol=1e-9)
        np.testing.assert_allclose(pos[-1]["value"], T1[:3, 3], atol=1e-9)
    moved = [np.linalg.norm(a[:3, 3] - b[:3, 3]) for a, b in zip(start, end, strict=True)]
    assert max(moved) > 0.1  # the arm really moves in the animation
    # the static page sends it after everything it moves
    assert umsgpack.unpackb(viewer.recording.packed_commands()[-1])["type"] == "set_animation"


def test_without_a_joint_path_the_planned_path_then_ik_to_grasp_and_lift(robot) -> None:
    viewer = RunViewer(robot)
    q0 = np.asarray(robot.home, float)
    planned = np.array([q0, q0 + 0.05])
    tcp = robot.kinematics.fk(q0 + 0.1)
    way = viewer.attempt_waypoints(None, planned, tcp, end=q0)
    assert way is not None and len(way) == 5  # planned (2), grasp, lift, the end
    np.testing.assert_allclose(way[:2], planned)
    np.testing.assert_allclose(robot.kinematics.fk(way[2])[:3, 3], tcp[:3, 3], atol=2e-3)
    lifted = robot.kinematics.fk(way[3])[:3, 3] - tcp[:3, 3]
    np.testing.assert_allclose(lifted, (0, 0, 0.10), atol=2e-3)
    np.testing.assert_allclose(way[-1], q0)
    assert viewer.attempt_waypoints(None, None, None, None) is None
    assert viewer.attempt_waypoints(np.zeros((4, 3)), None, None, None) is None  # TCP points


def test_a_later_attempt_replaces_the_animation_and_a_live_server_gets_it(robot) -> None:
    from ega.viz import LiveServer

    rec = SceneRecording()
    viewer = RunViewer(robot)
    q0 = np.asarray(robot.home, float)
    viewer.robot(q0)
    for k in range(2):
        viewer.attempt(None, "unstable", trajectory=np.array([q0, q0 + 0.1 * (k + 1)]))
    kinds = [umsgpack.unpackb(p)["type"] for p in viewer.recording.packed_commands()]
    assert kinds.count("set_animation") == 1
    with LiveServer() as server:
        sent = []
        server_send = server.send_packed

        def spy(kind: str, path: str, data: bytes) -> None:
            sent.append(kind)
            server_send(kind, path, data)

        server.send_packed = spy  # type: ignore[method-assign]
        viewer.recording.replay(server)
    assert sent[-1] == "set_animation"
    anim = robot_animation(viewer.robot_visual, joint_frames([q0, q0 + 0.2]))
    rec.set_animation(anim)
    assert unpacked_animation(rec) == anim
