"""The shared model writer: a small tree written as URDF (loaded by Pinocchio) and MJCF (loaded
by MuJoCo) gives the same masses, inertias, limits and frames as the tree itself."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ega.robot.description import (
    Geom,
    Joint,
    Link,
    MjcfStyle,
    Site,
    as_rotation,
    frame_poses,
    mjcf_text,
    urdf_text,
    write_or_check,
)

RZ90 = as_rotation([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
COLOURS = {"grey": (0.5, 0.5, 0.5, 1.0), "red": (0.9, 0.1, 0.1, 1.0)}
Q = {"shoulder": 0.4, "slide": 0.02, "finger_b": -0.3}


def _tree() -> Link:
    tip = Site("tip", (0.0, 0.0, 0.05), as_rotation([[1, 0, 0], [0, 0, -1], [0, 1, 0]]))
    finger_a = Link("finger_a", Joint("slide", "prismatic", (0.2, 0.0, 0.0), axis=(1.0, 0.0, 0.0),
                                      limits=(0.0, 0.04), speed=0.1, effort=50.0),
                    0.1, (Geom.box((0.01, 0.02, 0.05), (0.0, 0.0, 0.025), "red"),), sites=(tip,))
    finger_b = Link("finger_b", Joint("finger_b", "revolute", (0.2, 0.05, 0.0),
                                      axis=(0.0, 0.0, 1.0), limits=(-0.5, 0.5), speed=1.0,
                                      effort=2.0, mimic="shoulder"),
                    0.05, (Geom.sphere(0.01, (0.0, 0.0, 0.01), "red"),))
    tcp = Link("tcp", Joint("tcp_joint", "fixed", (0.25, 0.0, 0.01)), 0.0)
    arm = Link("arm", Joint("shoulder", "revolute", (0.0, 0.0, 0.3), RZ90, axis=(0.0, 1.0, 0.0),
                            limits=(-1.0, 2.0), speed=3.0, effort=40.0),
               2.0, (Geom.cylinder(0.03, 0.2, (0.1, 0.0, 0.0), "x", "grey"),
                     Geom.box((0.05, 0.06, 0.04), (0.2, 0.01, 0.0), "grey")),
               (finger_a, finger_b, tcp))
    return Link("base", None, 5.0, (Geom.cylinder(0.08, 0.3, (0.0, 0.0, 0.15), material="grey"),),
                (arm,))


@pytest.fixture(scope="module")
def urdf() -> str:
    return urdf_text(_tree(), name="toy", materials=COLOURS, header="test", digits=9)


@pytest.fixture(scope="module")
def mjcf() -> str:
    return mjcf_text(_tree(), model="toy", style=MjcfStyle(digits=9), materials=COLOURS,
                     sections={"actuator": ['<motor name="m" joint="shoulder"/>']})


def test_urdf_masses_inertias_and_limits_as_in_the_tree(urdf):
    model = pin.buildModelFromXML(urdf)
    arm = _tree().children[0]
    com, inertia = arm.inertial()
    jid = model.getJointId("shoulder")
    assert model.inertias[jid].mass == pytest.approx(2.0)
    assert np.allclose(model.inertias[jid].lever, com, atol=1e-9)
    assert np.allclose(model.inertias[jid].inertia, inertia, atol=1e-9)
    assert inertia[0, 1] != 0.0  # the off-centre box: a full inertia, not a diagonal one
    iq, iv = model.joints[jid].idx_q, model.joints[jid].idx_v
    assert (model.lowerPositionLimit[iq], model.upperPositionLimit[iq]) == (-1.0, 2.0)
    assert model.velocityLimit[iv] == 3.0 and model.effortLimit[iv] == 40.0
    slide = model.joints[model.getJointId("slide")]
    assert model.upperPositionLimit[slide.idx_q] == pytest.approx(0.04)
    mimic = ET.fromstring(urdf).find("joint[@name='finger_b']/mimic")
    assert mimic is not None and mimic.get("joint") == "shoulder"


def test_mjcf_masses_inertias_and_limits_as_in_the_tree(mjcf):
    model = mujoco.MjModel.from_xml_string(mjcf)
    arm = _tree().children[0]
    com, inertia = arm.inertial()
    body = model.body("arm")
    assert body.mass[0] == pytest.approx(2.0)
    assert np.allclose(body.ipos, com, atol=1e-9)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, body.iquat)
    R = R.reshape(3, 3)  # principal axes in the body frame
    assert np.allclose(R @ np.diag(body.inertia) @ R.T, inertia, atol=1e-9)
    assert np.allclose(model.joint("shoulder").range, (-1.0, 2.0))
    assert model.joint("slide").type[0] == mujoco.mjtJoint.mjJNT_SLIDE
    assert np.allclose(model.joint("slide").range, (0.0, 0.04))
    assert model.nbody == 1 + 4 and model.nsite == 2  # world + 4 bodies; the tcp is a site
    assert model.actuator("m").trnid[0] == model.joint("shoulder").id


def test_frames_agree_in_the_tree_pinocchio_and_mujoco(urdf, mjcf):
    T = frame_poses(_tree(), Q)
    pmodel = pin.buildModelFromXML(urdf)
    pdata = pmodel.createData()
    q = pin.neutral(pmodel)
    for name, value in Q.items():
        q[pmodel.joints[pmodel.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(pmodel, pdata, q)
    mmodel = mujoco.MjModel.from_xml_string(mjcf)
    mdata = mujoco.MjData(mmodel)
    for name, value in Q.items():
        mdata.qpos[mmodel.joint(name).qposadr[0]] = value
    mujoco.mj_kinematics(mmodel, mdata)
    for frame in ("tip", "tcp"):
        placement = pdata.oMf[pmodel.getFrameId(frame)]
        site = mdata.site(frame)
        assert np.allclose(T[frame][:3, 3], placement.translation, atol=1e-7)
        assert np.allclose(T[frame][:3, 3], site.xpos, atol=1e-7)
        assert np.allclose(T[frame][:3, :3], placement.rotation, atol=1e-7)
        assert np.allclose(T[frame][:3, :3], site.xmat.reshape(3, 3), atol=1e-7)
    assert np.allclose(T["finger_b"][:3, 3], mdata.body("finger_b").xpos, atol=1e-7)
    # the mimic joint follows its leader when not given
    follow = frame_poses(_tree(), {"shoulder": 0.4})["finger_b"]
    lead = frame_poses(_tree(), {"shoulder": 0.4, "finger_b": 0.4})["finger_b"]
    assert np.allclose(follow, lead)


def test_write_or_check_reports_stale_files(tmp_path, capsys):
    path = tmp_path / "model" / "toy.urdf"
    outputs = {path: "<robot/>\n"}
    assert write_or_check(outputs, ["--check"]) == 1  # missing
    assert write_or_check(outputs, []) == 0 and path.read_text() == "<robot/>\n"
    assert write_or_check(outputs, ["--check"]) == 0
    path.write_text("<robot name='edited'/>\n")
    capsys.readouterr()
    assert write_or_check(outputs, ["--check"]) == 1
    assert capsys.readouterr().err == f"stale: {path}\n"


def test_bad_parts_are_refused():
    with pytest.raises(ValueError, match="bad geom"):
        Geom("cone", (0.1, 0.2), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="kind"):
        Joint("j", "ball", (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="needs geoms"):
        Link("l", None, 1.0)


def test_style_data_sets_classes_joint_attributes_sites_and_extras():
    style = MjcfStyle(material_prefix="toy_", childclass="toy", geom_classes={"red": "soft"},
                      joint_attrs={"slide": {"class": "s", "type": None, "damping": 3.0},
                                   "shoulder": {"range": "0 1", "armature": 0.5}},
                      site_attrs={"size": 0.01, "rgba": (0, 1, 0, 1)},
                      extras={"arm": ['<camera name="eye"/>']})
    text = mjcf_text(_tree(), model="toy", style=style, materials=COLOURS)
    assert '<joint name="slide" class="s" axis="1 0 0" range="0 0.04" damping="3"/>' in text
    assert '<joint name="shoulder" axis="0 1 0" range="0 1" armature="0.5"/>' in text
    assert '<geom class="soft" type="box"' in text and 'material="toy_grey"' in text
    assert '<site name="tcp" pos="0.25 0 0.01" size="0.01" rgba="0 1 0 1"/>' in text
    assert '<body name="base" childclass="toy" gravcomp="1">' in text
    model = mujoco.MjModel.from_xml_string(text.replace('class="s" ', "").replace(
        'class="soft" ', "").replace(' childclass="toy"', ""))
    assert model.camera("eye").bodyid[0] == model.body("arm").id
