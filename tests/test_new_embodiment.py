"""``ega new embodiment``: the package it writes from a real arm-only URDF (example-robot-data's
UR5) registers, grasps a box and passes its own tests; bad input is one line; the docs show
what it prints."""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import re
import shlex
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ega.cli import cli

DOC = Path(__file__).resolve().parents[1] / "docs" / "adding-an-embodiment.md"
UR5_IN_SHARE = "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"


def _share() -> Path:
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    return Path(str(dist.locate_file("cmeel.prefix/share")))


@pytest.fixture(scope="module")
def ur5_urdf() -> Path:
    return _share() / UR5_IN_SHARE


def _new(*args: str) -> tuple[int, str, str]:
    res = CliRunner().invoke(cli, ["new", "embodiment", *args])
    return res.exit_code, res.stdout, res.stderr


@pytest.fixture(scope="module")
def generated(ur5_urdf, tmp_path_factory) -> tuple[str, Path, str]:
    """(name, package directory, what the command printed) of a UR5 package."""
    name = f"ur5t{uuid.uuid4().hex[:6]}"
    out = tmp_path_factory.mktemp("new")
    code, printed, err = _new(name, "--urdf", str(ur5_urdf), "--stroke", "0.085",
                              "--out", str(out))
    assert code == 0, err
    return name, out / f"ega-{name}", printed


def test_the_package_has_the_entry_point_the_plugin_the_model_and_tests(generated):
    name, pkg, printed = generated
    module = f"ega_{name}"
    pyproject = (pkg / "pyproject.toml").read_text()
    assert f'[project.entry-points.ega]\n{name} = "{module}"' in pyproject
    assert f"--ega-embodiment {name}" in pyproject
    plugin = (pkg / module / "__init__.py").read_text()
    assert "from ega.api import" in plugin and re.search(r"^from ega\.(?!api)", plugin, re.M) \
        is None, "the plugin imports ega through ega.api only"
    urdf = (pkg / module / "model" / f"{name}.urdf").read_text()
    assert '<link name="tcp"' in urdf and 'name="gripper_mount"' in urdf
    assert "package://example-robot-data" not in urdf and '<link name="world"' not in urdf
    meshes = sorted(p.name for p in (pkg / module / "model" / "meshes").iterdir())
    assert meshes == ["base.stl", "forearm.stl", "shoulder.stl", "upperarm.stl", "wrist1.stl",
                      "wrist2.stl", "wrist3.stl"]
    assert (pkg / "tests" / "test_plugin.py").is_file() and (pkg / "README.md").is_file()
    assert printed.splitlines()[0].startswith(f"wrote {pkg}/: {name} = ur5 (6 joints, "
                                              "base_link … tool0)")
    assert not list(pkg.parent.glob(".ega-*")), "the staging directory was left behind"


def test_the_generated_plugin_grasps_a_box_loaded_in_process(generated):
    """The CI-sized path: the plugin module registered with the plugin manager directly."""
    from ega.plugins.manager import get_plugin_manager
    from ega.sim.embodiment import require_simulated

    name, pkg, _ = generated
    sys.path.insert(0, str(pkg))
    manager = get_plugin_manager()
    try:
        module = importlib.import_module(f"ega_{name}")
        manager.remove_plugin(name)  # forget the cached registries
        manager.add_plugin(module, name)
        bot = require_simulated(manager.embodiments.get(name).factory())
        T = bot.kinematics.fk(bot.home)
        assert T[2, 2] < -0.99 and T[2, 3] == pytest.approx(0.30, abs=1e-3)
        assert not bot.kinematics.self_collision(bot.home)
        res = CliRunner().invoke(cli, ["grasp-test", "--embodiment", name, "--strict"])
        assert res.exit_code == 0, res.output
        assert "sensed:       successful" in res.output and "ground truth: held" in res.output
    finally:
        manager.remove_plugin(name)
        sys.path.remove(str(pkg))
        sys.modules.pop(f"ega_{name}", None)


ARM = """<robot name="toy">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
  <link name="l1"/>
</robot>
"""


@pytest.mark.parametrize("case, expected", [
    ("missing_urdf", r"nowhere\.urdf: urdf: no such file"),
    ("no_tip_link", r"tip link: no link 'flange9'; links: base, l1"),
    ("bad_name", r"NAME: name: 'Bad-Name': expected a lower-case Python identifier"),
    ("existing_out", r"ega-toy: --out: already exists"),
    ("no_xml", r"toy\.urdf: urdf: not XML"),
])
def test_bad_input_is_one_line_with_exit_status_2(tmp_path, case, expected):
    urdf = tmp_path / "toy.urdf"
    urdf.write_text("<robot" if case == "no_xml" else ARM)
    args = {"missing_urdf": ["toy", "--urdf", str(tmp_path / "nowhere.urdf")],
            "no_tip_link": ["toy", "--urdf", str(urdf), "--tip-link", "flange9"],
            "bad_name": ["Bad-Name", "--urdf", str(urdf)],
            "existing_out": ["toy", "--urdf", str(urdf)],
            "no_xml": ["toy", "--urdf", str(urdf)]}[case]
    if case == "existing_out":
        (tmp_path / "ega-toy").mkdir()
    code, _, err = _new(*args, "--out", str(tmp_path))
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("ega: error: "), err
    assert re.search(expected, err), err
    assert not list(tmp_path.glob(".ega-*"))


def _doc_blocks() -> list[list[str]]:
    return [b.strip("\n").splitlines()
            for b in re.findall(r"```[a-z]*\n(.*?)```", DOC.read_text(), flags=re.S)]


def test_the_docs_show_what_ega_new_prints(tmp_path, monkeypatch):
    blocks = _doc_blocks()
    at = next(i for i, b in enumerate(blocks) if any(ln.startswith("$ ega new embodiment ur5 ")
                                                     for ln in b))
    block = blocks[at]
    command = next(ln for ln in block if ln.startswith("$ ega new embodiment ur5 "))[2:]
    shown = block[block.index("$ " + command) + 1:]
    erd = str(_share() / "example-robot-data")
    args = shlex.split(command.replace("$ERD", erd))[1:]
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    assert len(shown) >= 5
    printed = {line.rstrip() for line in res.output.splitlines()}
    assert [line for line in shown if line.rstrip() not in printed] == []


def _pip(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "pip", "-q", *args], check=True, capture_output=True)


@pytest.mark.slow
def test_the_generated_package_installs_registers_grasps_and_passes_its_tests(generated):
    """The full path: pip install -e, ega embodiments, ega grasp-test, the package's pytest."""
    name, pkg, _ = generated
    env = {**os.environ, "MUJOCO_GL": "egl"}
    ega = [sys.executable, "-m", "ega.cli"]
    _pip("install", "--no-deps", "--no-build-isolation", "-e", str(pkg))
    try:
        listed = subprocess.run([*ega, "embodiments"], capture_output=True, text=True,
                                check=True, env=env).stdout
        assert re.search(rf"^{name}\s", listed, re.M), listed
        test = subprocess.run([*ega, "grasp-test", "--embodiment", name, "--strict"],
                              capture_output=True, text=True, env=env)
        assert test.returncode == 0, test.stdout + test.stderr
        own = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"],
                             cwd=pkg, capture_output=True, text=True, env=env)
        assert own.returncode == 0, own.stdout[-3000:]
        passed = re.search(r"(\d+) passed", own.stdout)
        assert passed and int(passed.group(1)) >= 14, own.stdout[-500:]  # 4 own + conformance
    finally:
        _pip("uninstall", "-y", f"ega-{name}")
    assert np.all([ep.name != name for ep in importlib.metadata.entry_points(group="ega")])


def test_a_small_arm_gets_its_workspace_and_a_drop_point_it_reaches(tmp_path):
    """The UR3 (0.5 m reach) reaches neither the default workspace's home nor the default drop
    point: with --workspace nearer its base it gets a home above it and a drop point beside
    it, both in reach (``ega.robot.home.unreachable``)."""
    urdf = _share() / "example-robot-data/robots/ur_description/urdf/ur3_robot.urdf"
    code, out, err = _new("ur3t", "--urdf", str(urdf), "--out", str(tmp_path / "a"))
    assert code == 2 and "choose a workspace the arm reaches" in err and "--workspace" in err
    code, out, err = _new("ur3t", "--urdf", str(urdf), "--stroke", "0.06", "--workspace",
                          "0.2,-0.15,0.35,0.15", "--out", str(tmp_path))
    assert code == 0, err
    assert "warning" not in out
    plugin = (tmp_path / "ega-ur3t" / "ega_ur3t" / "__init__.py").read_text()
    assert "WORKSPACE = ((0.2, -0.15, 0.0), (0.35, 0.15, 0.2))" in plugin
    point = re.search(r"^DROP_POINT = \((.*)\)$", plugin, re.M)
    assert point is not None
    x, y, z = (float(v) for v in point.group(1).split(","))
    assert (x, y) != (0.1, 0.45) and y > 0.15 and 0.2 <= z <= 0.25  # beside the workspace


@pytest.mark.parametrize("value", ["1,2,3", "0.5,0,0.3,0.2", "nan,0,1,1"])
def test_a_bad_workspace_is_one_usage_line(ur5_urdf, tmp_path, value):
    code, out, err = _new("ur5w", "--urdf", str(ur5_urdf), "--workspace", value,
                          "--out", str(tmp_path))
    assert code == 2 and "Invalid value for --workspace" in err
    assert not (tmp_path / "ega-ur5w").exists()
