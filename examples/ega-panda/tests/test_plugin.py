"""The ega-panda plugin: installed, registered, its model derived from example-robot-data.

Run with the conformance suite (``-p ega.testing`` is in this package's pytest ``addopts``)::

    pytest examples/ega-panda/tests --ega-embodiment panda
"""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys

import numpy as np
import pytest
from ega.api import Embodiment, PluginManager

from ega_panda import params as P
from ega_panda.model import share_dir, source_urdf, urdf_path


def test_plugin_is_installed():
    eps = {ep.name: ep for ep in importlib.metadata.entry_points(group="ega")}
    assert "panda" in eps, "not installed: pip install -e examples/ega-panda"
    assert eps["panda"].value == "ega_panda" and eps["panda"].dist.name == "ega-panda"
    manager = PluginManager()
    manager.load_entry_points()
    assert manager.embodiments.provider_of("panda") == "panda"  # the entry point's name
    spec = manager.embodiments.get("panda")
    assert spec.metadata["dof"] == 7 and spec.metadata["ega_types"] == [1, 2, 3, 4]
    bot = spec.factory()
    assert isinstance(bot, Embodiment) and bot.name == "panda"


def test_importing_the_plugin_is_cheap():
    code = ("import sys, ega_panda; ega_panda.Panda(); "
            "print(sorted(m for m in ('pinocchio', 'mujoco') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_model_comes_from_the_installed_package_unchanged_but_for_the_tcp():
    assert source_urdf().is_relative_to(share_dir())
    derived, original = urdf_path().read_text(), source_urdf().read_text()
    assert "package://example-robot-data/" in derived
    assert derived.replace(derived[derived.index('  <link name="tcp"/>'):
                                   derived.rindex("</robot>")], "") == original


def test_published_limits_agree_with_the_urdf():
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(source_urdf()))
    for i, name in enumerate(P.ARM_JOINTS):
        jid = model.getJointId(name)
        q = model.joints[jid].idx_q
        assert (model.lowerPositionLimit[q], model.upperPositionLimit[q]) == \
            pytest.approx(P.JOINT_LIMITS[i])
        assert model.velocityLimit[model.joints[jid].idx_v] == pytest.approx(P.JOINT_SPEEDS[i])
        assert model.effortLimit[model.joints[jid].idx_v] == pytest.approx(P.JOINT_TORQUES[i])


def test_tcp_lies_between_the_pads_with_x_from_vf2_to_vf1():
    from ega_panda import Panda

    bot = Panda()
    kin = bot.kinematics_at(0.06)
    q = bot.home
    T = kin.fk(q)
    left = kin.frame_pose(q, "panda_leftfinger")[:3, 3]
    right = kin.frame_pose(q, "panda_rightfinger")[:3, 3]
    assert np.allclose(T[:3, 3] - 0.5 * (left + right), T[:3, 2] * (P.TCP_IN_HAND - 0.0584),
                       atol=1e-9)
    assert np.allclose((left - right) / np.linalg.norm(left - right), T[:3, 0], atol=1e-9)
    assert np.linalg.norm(left - right) == pytest.approx(0.06)


def test_the_srdf_keeps_home_and_random_poses_free_of_false_self_collisions():
    from ega_panda import Panda

    kin = Panda().kinematics
    assert not kin.self_collision(Panda().home)
    qs = kin.random_configuration(np.random.default_rng(0), 50)
    assert sum(kin.self_collision(q) for q in qs) < 25
