"""Scene content: the named paths exist, counts match the input, colours follow the code."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ega.geometry.oppositions import CLOSE, Oppositions
from ega.plugins.manager import get_plugin_manager
from ega.primitives import PrimitiveSet
from ega.robot.filters import VERDICTS
from ega.viz import RobotVisual, RunViewer, SceneRecording, scene, shapes
from ega.viz.colors import EGA_COLORS, OUTCOME_COLORS, VERDICT_COLORS

from .helpers import attribute, material_color, object_type


@pytest.fixture(scope="module")
def world():
    from ega.sim import build_world, load_scene

    w = build_world(load_scene("default"))
    yield w
    w.close()


@pytest.fixture(scope="module")
def prims(world) -> PrimitiveSet:
    return get_plugin_manager().vision_backends.get("oracle").factory().perceive(world.capture())


@pytest.fixture(scope="module")
def robot():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


def grasps_of(n: int, ega: list[int] | None = None) -> Oppositions:
    tcp = np.tile(np.eye(4), (n, 1, 1))
    tcp[:, 0, 3] = np.linspace(0.3, 0.5, n)
    return Oppositions(tcp=tcp, aperture=np.full(n, 0.03), sense=np.full(n, CLOSE, np.int8),
                       ega=np.array(ega or [1 + k % 4 for k in range(n)], np.int8),
                       parents=np.zeros((n, 2), np.int64), contours=np.zeros((n, 2), np.int64),
                       normal=np.tile([0, 0, 1.0], (n, 1)), parent_distance=np.full(n, 0.02),
                       source=np.arange(n))


def test_objects_are_named_with_their_geoms_and_colours(world) -> None:
    rec = SceneRecording()
    paths = scene.draw_world(rec, world)
    assert paths == [f"/ega/objects/{o.name}" for o in world.objects]
    assert rec.object_at("/ega/floor") is not None
    for path, obj in zip(paths, world.objects, strict=True):
        assert len(rec.children(path)) == len(obj.geom_ids)
        c = material_color(rec, f"{path}/g0")
        rgb = np.array([(c >> 16) & 255, (c >> 8) & 255, c & 255]) / 255
        np.testing.assert_allclose(rgb, obj.color, atol=1 / 255)
    assert set(rec.children("/ega/objects")) == {o.name for o in world.objects}
    before = rec.command_count
    scene.draw_objects(rec, world)  # a second draw only moves them
    assert rec.command_count - before == len(world.objects)


def test_repeated_object_names_get_their_index() -> None:
    w = SimpleNamespace(objects=[SimpleNamespace(name=n) for n in ("cup", "heavy", "heavy")])
    assert scene.object_paths(w) == ["/ega/objects/cup", "/ega/objects/heavy_1",
                                     "/ega/objects/heavy_2"]


def test_primitives_contours_and_cameras(world, prims) -> None:
    rec = SceneRecording()
    n = scene.draw_primitives(rec, prims)
    assert n == 3 * len(prims)
    pos = attribute(rec, "/ega/primitives", "position")
    col = attribute(rec, "/ega/primitives", "color")
    assert len(pos) == 2 * n
    np.testing.assert_allclose(col[0:2 * len(prims):2], prims.color_middle, atol=1e-6)
    np.testing.assert_allclose((pos[0:2 * len(prims):2] + pos[1:2 * len(prims):2]) / 2,
                               prims.position, atol=1e-6)
    seg = np.linalg.norm(pos[1:2 * len(prims):2] - pos[0:2 * len(prims):2], axis=1)
    np.testing.assert_allclose(seg, 0.01, atol=1e-6)
    m = scene.draw_contours(rec, prims)
    assert m == sum(max(len(c) - 1, 0) for c in prims.contours)
    assert len(attribute(rec, "/ega/contours", "position")) == 2 * m
    scene.draw_cameras(rec, world.rig.calibration)
    for side in ("left", "right"):
        assert object_type(rec, f"/ega/cameras/{side}") == "LineSegments"
        pts = attribute(rec, f"/ega/cameras/{side}", "position")
        assert len(pts) == 16
        np.testing.assert_allclose(pts[0], getattr(world.rig.calibration, side).position,
                                   atol=1e-6)


def test_hypotheses_one_glyph_each_coloured_by_type_then_verdict() -> None:
    grasps = grasps_of(8)
    rec = SceneRecording()
    assert scene.draw_hypotheses(rec, grasps) == 8
    assert rec.children("/ega/hypotheses") == [str(k) for k in range(8)]
    for k in range(8):
        col = attribute(rec, f"/ega/hypotheses/{k}", "color")
        np.testing.assert_allclose(col, np.tile(EGA_COLORS[int(grasps.ega[k])], (8, 1)),
                                   atol=1e-6)
    verdicts = (list(VERDICTS) + ["accepted", "tool_collision"])[:8]
    scene.draw_hypotheses(rec, grasps, verdicts, limit=7)  # replaces the earlier glyphs
    assert rec.children("/ega/hypotheses") == [str(k) for k in range(7)]
    for k in range(7):
        col = attribute(rec, f"/ega/hypotheses/{k}", "color")[0]
        want = VERDICT_COLORS.get(verdicts[k], EGA_COLORS[int(grasps.ega[k])])
        np.testing.assert_allclose(col, want, atol=1e-6)


def test_glyph_opening_is_the_aperture_along_x_tcp() -> None:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # approach straight down
    T[:3, 3] = (0.4, 0.0, 0.1)
    a, b = scene.glyph_segments(T[None], [0.05])
    np.testing.assert_allclose(a[0, 0], (0.375, 0.0, 0.1 + 0.02), atol=1e-12)  # finger base
    np.testing.assert_allclose(b[0, 0], (0.375, 0.0, 0.1 - 0.02), atol=1e-12)  # fingertip
    np.testing.assert_allclose(b[0, 1] - b[0, 0], (0.05, 0.0, 0.0), atol=1e-12)


def test_robot_from_its_urdf_then_only_moved(robot) -> None:
    rec = SceneRecording()
    vis = RobotVisual.of(robot)
    paths = vis.draw(rec, robot.home)
    assert len(paths) == len(vis.visuals) == len(rec.children("/ega/robot")) > 0
    before = rec.command_count
    vis.draw(rec, robot.home + 0.1)
    assert rec.command_count - before == len(paths)  # set_transform only
    tcp = robot.kinematics.fk(robot.home)
    poses = vis.geom_poses(robot.home)
    assert min(np.linalg.norm(P[:3, 3] - tcp[:3, 3]) for P in poses) < 0.1


def test_run_viewer_capture_and_attempt(world, prims, robot) -> None:
    viewer = RunViewer(robot, max_hypotheses=5)
    grasps = grasps_of(9)
    filtered = SimpleNamespace(verdict=np.array(["accepted"] + ["not_evaluated"] * 8),
                               paths={0: np.array([robot.home, robot.home + 0.05])})
    viewer.capture(world, prims, grasps, filtered)
    rec = viewer.recording
    for path in ("/ega/floor", "/ega/primitives", "/ega/contours", "/ega/cameras/left",
                 "/ega/hypotheses/4", "/ega/objects/cup"):
        assert rec.has(path), path
    assert not rec.has("/ega/hypotheses/5") and not rec.has("/ega/robot")  # no robot in world
    viewer.attempt(0, SimpleNamespace(label=SimpleNamespace(value="collision")))
    traj = attribute(rec, "/ega/trajectory", "position")
    np.testing.assert_allclose(traj[0], robot.kinematics.fk(robot.home)[:3, 3], atol=1e-6)
    np.testing.assert_allclose(traj[-1], grasps.tcp[0, :3, 3], atol=1e-6)
    assert material_color(rec, "/ega/outcome") == shapes.hex_color(OUTCOME_COLORS["collision"])
    viewer.attempt(None, "successful", trajectory=np.array([[0.4, 0, 0.3], [0.4, 0, 0.1]]))
    assert rec.children("/ega/attempts") == ["0", "1"]
    viewer.robot(robot.home)
    assert rec.has("/ega/robot")


def test_surface_and_occupancy_are_drawn_as_coloured_points() -> None:
    from ega.robot.occupancy import EDGE, HIDDEN, SURFACE, OccupancyMap

    state = np.zeros((4, 4, 4), np.uint8)
    state[0, 0, 0], state[1, 1, 1], state[2, 2, 2] = SURFACE, EDGE, HIDDEN
    rec = SceneRecording()
    assert scene.draw_occupancy(rec, OccupancyMap((0, 0, 0), 0.01, state)) == 3
    obj = rec.object_at("/ega/occupancy")
    assert obj is not None and "Points" in repr(obj)
