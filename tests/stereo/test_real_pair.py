"""A real rectified pair with true disparity: Middlebury 2014 "Motorcycle" at a quarter of its
size, as scikit-image ships it (inside its wheel; nothing is downloaded), written by
``benchmarks/real_pair.py``, read through its Middlebury ``calib.txt`` and perceived with the
stereo backend's defaults (issue #13)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ega.calibration.files import read_stereo_calibration, write_stereo_calibration
from ega.cli import cli

pytest.importorskip("skimage.data")
SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "real_pair.py"


@pytest.fixture(scope="module")
def pair(tmp_path_factory) -> Path:
    spec = importlib.util.spec_from_file_location("real_pair", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.write_pair(tmp_path_factory.mktemp("motorcycle"))


def _perceive(pair: Path, calib: Path) -> dict:
    res = CliRunner().invoke(cli, [
        "perceive", "--left", str(pair / "left.png"), "--right", str(pair / "right.png"),
        "--calib", str(calib), "--truth-disparity", str(pair / "disp.npy"),
        "--out", str(pair / "p.json"), "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.output)


def test_the_middlebury_calibration_is_read_with_its_depth_range(pair):
    calib = read_stereo_calibration(pair / "calib.txt")
    assert calib.baseline == pytest.approx(0.193001)
    assert (calib.left.width, calib.left.height) == (741, 500)
    assert calib.right.K[0, 2] - calib.left.K[0, 2] == pytest.approx(31.086)  # doffs
    near, far = calib.depth_range
    fB = 994.978 * 0.193001
    assert near == pytest.approx(fB / (68 + 31.086)) and far == pytest.approx(fB / 31.086)
    truth = np.load(pair / "disp.npy")
    z = fB / (truth[np.isfinite(truth)] + 31.086)  # every true depth lies in the range
    assert near <= z.min() and z.max() <= far


def test_dense_and_accurate_primitives_on_the_real_pair(pair):
    """Floors a little under what the backend gives today (1,598 primitives, 87.4 % within
    1 px, median 0.27 px; docs/stereo.md), beside OpenCV's SGBM at Canny edges."""
    out = _perceive(pair, pair / "calib.txt")
    ours, sgbm = out["truth"]["primitives"], out["truth"]["sgbm_canny"]
    assert out["primitives"] >= 1000
    assert ours["count"] >= 0.75 * out["primitives"]  # the truth has holes (occlusions)
    assert ours["within"] >= 0.85 and ours["median"] <= 0.30
    assert ours["within_3x3"] >= 0.90
    assert sgbm["within"] >= 0.85  # the reference itself works on this pair


def test_two_measurements_must_agree_at_depth_jumps(pair):
    """``recon.near_side_agreement``: at a depth jump an edge match is dropped when its near
    side disagrees, and a near-side match is kept only when the dense near side confirms it.
    On this pair that takes 1 in 9 primitives away and the share within 1 px up by about three
    points (84.4 → 87.4 %)."""
    out = _perceive(pair, pair / "calib.txt")
    off = CliRunner().invoke(cli, [
        "perceive", "--left", str(pair / "left.png"), "--right", str(pair / "right.png"),
        "--calib", str(pair / "calib.txt"), "--truth-disparity", str(pair / "disp.npy"),
        "--out", str(pair / "p_off.json"), "--json", "-o", "recon.near_side_agreement=-1"])
    assert off.exit_code == 0, off.output
    off = json.loads(off.output)
    assert 0.75 * off["primitives"] < out["primitives"] < off["primitives"]
    assert out["truth"]["primitives"]["within"] > off["truth"]["primitives"]["within"] + 0.015


def test_a_calibration_without_depths_searches_the_full_range(pair):
    """The same pair through a plain OpenCV stereo.yml (no ``depth_range``): the dense match
    searches every disparity instead of a table's 0.4–2 m, where this scene (2–5 m) has none."""
    calib = read_stereo_calibration(pair / "calib.txt")
    plain = pair / "stereo.yml"
    write_stereo_calibration(plain, type(calib)(calib.left, calib.right))
    assert read_stereo_calibration(plain).depth_range is None
    out = _perceive(pair, plain)
    assert out["primitives"] >= 1000 and out["truth"]["primitives"]["within"] >= 0.80
