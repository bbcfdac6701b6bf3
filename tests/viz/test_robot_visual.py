"""The robot's visuals from real URDFs: COLLADA meshes load (pycollada); a mesh that cannot be
loaded falls back to its link's collision geometry with one warning line, never a traceback."""

from __future__ import annotations

import importlib.metadata
import logging
from pathlib import Path

import numpy as np
import pytest

from ega.viz import RobotVisual, SceneRecording
from ega.viz.urdf import read_visuals, resolve_mesh
from tests.viz.helpers import object_type

PANDA_URDF = "example-robot-data/robots/panda_description/urdf/panda.urdf"


@pytest.fixture(scope="module")
def share() -> Path:
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    root = Path(str(dist.locate_file("cmeel.prefix/share")))
    if not (root / PANDA_URDF).is_file():
        pytest.skip(f"no {PANDA_URDF} in example-robot-data {dist.version}")
    return root


def test_collada_visuals_of_a_third_party_urdf_load(share: Path, caplog) -> None:
    urdf = share / PANDA_URDF
    dae = [line for line in urdf.read_text().splitlines() if ".dae" in line]
    assert len(dae) >= 10  # the Panda's visuals really are COLLADA
    with caplog.at_level(logging.WARNING, logger="ega"):
        vis = RobotVisual(urdf, [f"panda_joint{i}" for i in range(1, 8)],
                          package_dirs=[str(share)])
    assert caplog.records == []
    assert len(vis.visuals) == len(dae)
    assert all(v.kind == "mesh" and not v.fallback for v in vis.visuals)
    assert all(v.faces is not None and len(v.faces) > 100 for v in vis.visuals)
    # the COLLADA materials' colours: the Panda is white with a dark base
    assert {v.rgba for v in vis.visuals} >= {(1.0, 1.0, 1.0, 1.0)}
    rec = SceneRecording()
    paths = vis.draw(rec, np.zeros(7))
    assert paths[0] == "/ega/robot/panda_link0_0" and object_type(rec, paths[0]) == "Mesh"
    hand = vis.geom_poses(np.zeros(7))[[v.link for v in vis.visuals].index("panda_hand")]
    assert 0.8 < hand[2, 3] < 1.0  # the Panda's hand at q = 0: about 0.93 m up


BROKEN = """<?xml version="1.0"?>
<robot name="broken">
  <material name="steel"><color rgba="0.5 0.5 0.6 1"/></material>
  <link name="base">
    <visual><geometry><mesh filename="meshes/missing.stl"/></geometry>
      <material name="steel"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <visual><geometry><mesh filename="meshes/bad.dae"/></geometry></visual>
    <collision><geometry><cylinder radius="0.02" length="0.2"/></geometry></collision>
  </link>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tip"/></joint>
  <link name="tip">
    <visual><geometry><mesh filename="package://nowhere/tip.obj"/></geometry></visual>
    <visual><origin xyz="0 0 0.3"/><geometry><sphere radius="0.01"/></geometry></visual>
  </link>
</robot>
"""


def test_unloadable_meshes_fall_back_with_one_line_each(tmp_path: Path, caplog) -> None:
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "bad.dae").write_text("not COLLADA")
    urdf = tmp_path / "broken.urdf"
    urdf.write_text(BROKEN)
    with caplog.at_level(logging.WARNING, logger="ega"):
        vis = RobotVisual(urdf, ["j1"])
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 3 and all("\n" not in m and str(urdf) in m for m in lines), lines
    assert "meshes/missing.stl" in lines[0] and "no such file" in lines[0]
    assert "collision geometry" in lines[0]
    assert "meshes/bad.dae" in lines[1] and "collision geometry" in lines[1]
    assert "package://nowhere/tip.obj" in lines[2] and "drawing nothing" in lines[2]
    by_name = {v.name: v for v in vis.visuals}
    assert sorted(by_name) == ["arm_0", "base_0", "tip_0"]
    base, arm, tip = by_name["base_0"], by_name["arm_0"], by_name["tip_0"]
    assert base.fallback and base.kind == "box" and base.size == (0.1, 0.2, 0.1)
    assert base.rgba == (0.5, 0.5, 0.6, 1.0)  # the visual's (named) material is kept
    assert arm.fallback and arm.kind == "cylinder" and arm.size == (0.02, 0.2)
    assert not tip.fallback and tip.kind == "sphere"  # the tip's second visual still drawn
    poses = dict(zip(by_name, vis.geom_poses([0.0]), strict=True))
    np.testing.assert_allclose(poses["base_0"][:3, 3], (0, 0, 0.05))  # the collision origin
    np.testing.assert_allclose(poses["tip_0"][:3, 3], (0, 0, 0.4))
    rec = SceneRecording()
    assert len(vis.draw(rec, [0.5])) == 3 and rec.has("/ega/robot/arm_0")


def test_mesh_paths_resolve_like_pinocchio(tmp_path: Path, monkeypatch) -> None:
    pkg = tmp_path / "share" / "pkg" / "m.stl"
    pkg.parent.mkdir(parents=True)
    pkg.write_text("")
    assert resolve_mesh("package://pkg/m.stl", tmp_path, [tmp_path / "x", tmp_path / "share"]) \
        == pkg
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "share"))
    assert resolve_mesh("package://pkg/m.stl", tmp_path, []) == pkg
    assert resolve_mesh("file:///a/b.dae", tmp_path, []) == Path("/a/b.dae")
    assert resolve_mesh("meshes/c.obj", tmp_path, []) == tmp_path / "meshes" / "c.obj"


def test_a_urdf_that_is_not_xml_is_one_input_error(tmp_path: Path) -> None:
    from ega.errors import InputError

    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot")
    with pytest.raises(InputError, match="bad.urdf"):
        read_visuals(bad)
