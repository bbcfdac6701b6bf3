"""``pytest -p ega.testing``: the conformance suite, parametrised over the embodiments."""

from __future__ import annotations

import subprocess
import sys

import pytest

from ega.plugins.manager import get_plugin_manager


def _pytest(tmp_path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "ega.testing", "-q",
                           "-p", "no:cacheprovider", *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)


def test_collects_the_suite_for_every_registered_embodiment(tmp_path):
    out = _pytest(tmp_path, "--co").stdout
    for name in get_plugin_manager().embodiments.names():
        assert f"ega.testing.conformance::test_ik_round_trip[{name}]" in out
    assert "test_driving_the_hand_into_the_floor_is_sensed_collision[rx60_parallel]" in out


def test_one_embodiment_runs_and_passes(tmp_path):
    res = _pytest(tmp_path, "--ega-embodiment", "rx60_parallel")
    assert res.returncode == 0, res.stdout[-3000:]
    assert " passed" in res.stdout and "failed" not in res.stdout


def test_an_unknown_embodiment_is_a_usage_error(tmp_path):
    res = _pytest(tmp_path, "--co", "--ega-embodiment", "nope")
    assert res.returncode != 0
    assert "unknown embodiment 'nope'; valid:" in res.stdout + res.stderr


@pytest.mark.parametrize("flag, present", [("off", False), ("on", True)])
def test_the_suite_can_be_switched(tmp_path, flag, present):
    (tmp_path / "test_nothing.py").write_text("def test_nothing():\n    pass\n")
    out = _pytest(tmp_path, "--co", "test_nothing.py", "--ega-conformance", flag).stdout
    assert ("ega.testing.conformance::" in out) is present
