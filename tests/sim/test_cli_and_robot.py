"""``ega objects``, ``ega scene show|render``, and attaching a robot to the world."""

from __future__ import annotations

import json

import cv2
import mujoco
import numpy as np
import pytest
from click.testing import CliRunner

from ega.cli import cli
from ega.sim import RobotAttachment, build_world, library, load_scene


def test_objects_lists_the_library():
    res = CliRunner().invoke(cli, ["objects", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)["objects"]
    assert [r["name"] for r in rows] == library.names()
    assert all({"mass", "size", "color", "description"} <= set(r) for r in rows)
    res = CliRunner().invoke(cli, ["objects"])
    assert res.exit_code == 0 and "heavy" in res.output


def test_scene_show_json():
    res = CliRunner().invoke(cli, ["scene", "show", "default", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["settle"]["ok"] and len(doc["objects"]) == 4
    assert np.array(doc["objects"][0]["T_world_object"]).shape == (4, 4)


def test_scene_render_writes_everything(tmp_path):
    out = tmp_path / "out"
    res = CliRunner().invoke(cli, ["scene", "render", "single:mug", "--out", str(out)])
    assert res.exit_code == 0, res.output
    left = cv2.imread(str(out / "left.png"))
    assert left.shape == (480, 640, 3)
    depth = np.load(out / "depth.npy")
    mm = cv2.imread(str(out / "depth_mm.png"), cv2.IMREAD_UNCHANGED)
    assert mm.dtype == np.uint16 and np.allclose(mm, depth * 1000, atol=0.6)
    seg = np.load(out / "segmentation.npy")
    poses = json.loads((out / "poses.json").read_text())
    assert np.isin(seg, poses["objects"][0]["geom_ids"]).any()
    fs = cv2.FileStorage(str(out / "stereo.yml"), cv2.FILE_STORAGE_READ)
    K1, T = fs.getNode("K1").mat(), fs.getNode("T").mat()
    assert np.allclose(K1, [[540, 0, 319.5], [0, 540, 239.5], [0, 0, 1]])
    assert np.allclose(T.ravel(), [-0.12, 0, 0])
    for name in ("D1", "K2", "D2", "R", "P1", "P2", "Q", "T_world_left"):
        assert not fs.getNode(name).empty(), name
    assert int(fs.getNode("image_width").real()) == 640
    fs.release()
    reader = pytest.importorskip("ega.calibration.files")
    calib = reader.read_stereo_calibration(out / "stereo.yml")
    expected = load_scene("single:mug").rig.calibration()
    for a, b in ((calib.left, expected.left), (calib.right, expected.right)):
        assert np.allclose(a.K, b.K) and np.allclose(a.T_world_camera, b.T_world_camera)


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\nmass = -2\n')
    res = CliRunner().invoke(cli, ["scene", "show", str(p)])
    assert res.exit_code == 2
    assert res.output.strip() == f"ega: error: {p}: object[0].mass: expected a positive number"
    res = CliRunner().invoke(cli, ["scene", "show", "nosuch"])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1


ARM = """<mujoco><worldbody><body name="base">
  <geom type="cylinder" size="0.05 0.1" pos="0 0 0.1"/>
  <body name="link" pos="0 0 0.2"><joint name="j1" type="hinge" axis="0 0 1"/>
    <geom type="box" size="0.15 0.02 0.02" pos="0.15 0 0"/><site name="tcp" pos="0.3 0 0"/>
  </body></body></worldbody>
  <actuator><position name="a1" joint="j1" kp="50"/></actuator></mujoco>"""


def test_a_robot_attaches_with_a_prefix_and_base_pose():
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.3, 0.0]
    homed = []
    robot = RobotAttachment(mujoco.MjSpec.from_string(ARM), T, "arm/",
                            init=lambda m, d: homed.append(m.nu))
    world = build_world(load_scene("default"), robot)
    m = world.model
    assert homed == [1] and m.nu == 1 and m.actuator(0).name == "arm/a1"
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "arm/base")
    assert np.allclose(world.data.xpos[base], [0.0, 0.3, 0.0])
    assert world.settle_report.ok
    robot_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] in (base, base + 1)}
    assert not robot_geoms & world.object_geom_ids
    assert not robot_geoms & set(world.surface_geom_ids)
    world.close()


def test_one_robot_attachment_builds_many_worlds():
    """MuJoCo attaches a child spec by reference, once: every world attaches its own copy, so a
    scene drawn again (or any rebuild) from the same attachment works, and the robot's spec is
    left as it was."""
    spec = mujoco.MjSpec.from_string(ARM)
    robot = RobotAttachment(spec, np.eye(4), "arm/")
    worlds = [build_world(load_scene("single:box_small"), robot, settle=False) for _ in range(3)]
    assert [w.model.nu for w in worlds] == [1, 1, 1]
    assert all(w.model.actuator(0).name == "arm/a1" for w in worlds)
    assert robot.spec() is spec and spec.compile().actuator(0).name == "a1"
    for w in worlds:
        w.close()
