"""Reading OpenCV stereo calibrations (stereo.yml; intrinsics.yml + extrinsics.yml) and real
image pairs: good files round-trip, every bad case is one InputError naming file and node."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from ega.calibration.files import read_stereo_calibration, write_stereo_calibration
from ega.cli import cli
from ega.errors import InputError
from ega.io.images import read_stereo_capture

from .synthetic import render, rig, tilted_quad


def _write(path: Path, nodes: dict[str, object]) -> Path:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for name, value in nodes.items():
        fs.write(name, value)
    fs.release()
    return path


def _nodes(calib) -> dict[str, object]:
    return {"image_width": 640, "image_height": 480, "K1": calib.left.K,
            "D1": np.zeros((1, 5)), "K2": calib.right.K, "D2": np.zeros((1, 5)),
            "R": calib.R, "T": calib.T.reshape(3, 1)}


def test_stereo_yml_round_trip(tmp_path: Path) -> None:
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(np.array([0.1, 0.2, 0.3]))[0]
    T[:3, 3] = (1.0, 2.0, 3.0)
    calib = rig(T, cv2.Rodrigues(np.array([0.01, -0.02, 0.0]))[0], np.array([-0.12, 0.01, 0]))
    write_stereo_calibration(tmp_path / "a.yml", calib, world_frame=True)
    back = read_stereo_calibration(tmp_path / "a.yml")
    assert np.allclose(back.left.T_world_camera, T)
    assert np.allclose(back.right.T_world_camera, calib.right.T_world_camera)
    assert (back.left.width, back.left.height) == (640, 480)
    write_stereo_calibration(tmp_path / "b.yml", calib)
    back = read_stereo_calibration(tmp_path / "b.yml")
    assert np.allclose(back.left.T_world_camera, np.eye(4))  # world = left camera
    assert np.allclose(back.R, calib.R) and np.allclose(back.T, calib.T)
    assert back.depth_range is None  # a plain OpenCV calibration: the depths are unknown
    ranged = dataclasses.replace(calib, depth_range=(0.4, 2.0))
    write_stereo_calibration(tmp_path / "c.yml", ranged)
    assert read_stereo_calibration(tmp_path / "c.yml").depth_range == (0.4, 2.0)


def test_reads_the_simulators_stereo_yml(tmp_path: Path) -> None:
    """As ``ega scene render`` writes it: with the rectification and the world frame."""
    T = np.eye(4)
    T[:3, 3] = (0.5, 0.0, 0.7)
    calib = rig(T)
    write_stereo_calibration(tmp_path / "stereo.yml", calib, world_frame=True,
                             rectification=True)
    import cv2

    fs = cv2.FileStorage(str(tmp_path / "stereo.yml"), cv2.FILE_STORAGE_READ)
    assert np.allclose(fs.getNode("R1").mat(), np.eye(3))  # a rectified pair: no rotation
    assert fs.getNode("P2").mat()[0, 3] == pytest.approx(-0.12 * calib.left.K[0, 0])
    fs.release()
    back = read_stereo_calibration(tmp_path)  # a folder holding stereo.yml
    assert np.allclose(back.left.T_world_camera, T)
    assert back.baseline == pytest.approx(0.12)
    simulated = pytest.importorskip("ega.sim.rig").RigConfig().calibration()
    write_stereo_calibration(tmp_path / "sim.yml", simulated, world_frame=True,
                             rectification=True)
    assert read_stereo_calibration(tmp_path / "sim.yml").depth_range == simulated.depth_range


def test_opencv_sample_layout(tmp_path: Path) -> None:
    calib = rig()
    _write(tmp_path / "intrinsics.yml", {"M1": calib.left.K, "D1": np.zeros((1, 5)),
                                         "M2": calib.right.K, "D2": np.zeros((1, 5))})
    _write(tmp_path / "extrinsics.yml", {"R": calib.R, "T": calib.T.reshape(3, 1),
                                         "R1": np.eye(3), "R2": np.eye(3)})
    back = read_stereo_calibration(tmp_path / "intrinsics.yml", image_size=(640, 480))
    assert np.allclose(back.T, calib.T) and back.left.width == 640
    with pytest.raises(InputError, match="image_width: missing"):
        read_stereo_calibration(tmp_path / "intrinsics.yml")
    (tmp_path / "extrinsics.yml").unlink()
    with pytest.raises(InputError, match=r"extrinsics\.yml: file: not found"):
        read_stereo_calibration(tmp_path / "intrinsics.yml", image_size=(640, 480))


BAD_CASES = {
    "missing matrix": (lambda n: n.pop("K2"), "K2: missing; expected a 3x3 camera matrix"),
    "wrong shape": (lambda n: n.update(R=np.eye(3)[:, :2].copy()),
                    "R: expected a 3x3 rotation matrix, got 3x2"),
    "non-orthonormal": (lambda n: n.update(R=np.diag([1.0, 1.0, 1.1])),
                        "R: expected an orthonormal rotation"),
    "singular": (lambda n: n.update(R=np.diag([1.0, 1.0, 0.0])),
                 "R: expected an orthonormal rotation"),
    "reflection": (lambda n: n.update(R=np.diag([1.0, 1.0, -1.0])),
                   "R: expected an orthonormal rotation"),
    "zero baseline": (lambda n: n.update(T=np.zeros((3, 1))), "T: expected a 3x1 translation "
                      "[m] (the baseline) of at least 0.0001 m, got 0"),
    "huge baseline": (lambda n: n.update(T=np.array([[1e300], [0.0], [0.0]])),
                      "T: expected a 3x1 translation [m] of at most 100 m"),
    "T shape": (lambda n: n.update(T=np.zeros((2, 1))), "T: expected a 3x1 translation"),
    "bad K": (lambda n: n.update(K1=np.zeros((3, 3))), "K1: expected a 3x3 camera matrix"),
    "distortion size": (lambda n: n.update(D1=np.zeros((1, 3))),
                        "D1: expected 4, 5, 8, 12 or 14 distortion coefficients, got 3"),
    "image size": (lambda n: n.update(image_width=-5), "image_width: expected a positive"),
    "world pose": (lambda n: n.update(T_world_left=np.ones((4, 4))),
                   "T_world_left: expected a 4x4 rigid pose"),
    "depth range reversed": (lambda n: n.update(depth_range=np.array([[2.0, 0.4]])),
                             "depth_range: expected [near, far] depths [m] with 0 < near < far, "
                             "got [2.0, 0.4]"),
    "depth range size": (lambda n: n.update(depth_range=np.array([[0.4, 1.0, 2.0]])),
                         "depth_range: expected [near, far] depths [m]"),
    # #14: a matrix given as a string was a cv2 traceback; a 1e-9 px focal length and a 1e10
    # distortion coefficient were accepted and gave 0 primitives with exit 0
    "matrix as string": (lambda n: n.update(K1="a string"),
                         "K1: expected a 3x3 camera matrix"),
    "tiny focal": (lambda n: n.update(K1=np.diag([1e-9, 1e-9, 1.0])),
                   "K1: expected focal lengths fx, fy in [10, 100000] px, got 1e-09"),
    "huge distortion": (lambda n: n.update(D2=np.array([[1e10, 0, 0, 0, 0]])),
                        "D2: expected distortion coefficients within ±1000, got 1e+10"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_file_is_one_input_error(tmp_path: Path, case: str) -> None:
    nodes = _nodes(rig())
    edit, message = BAD_CASES[case]
    edit(nodes)
    path = _write(tmp_path / "stereo.yml", nodes)
    with pytest.raises(InputError) as info:
        read_stereo_calibration(path)
    text = str(info.value)
    assert text.startswith(str(path)) and message in text and "\n" not in text


def test_not_a_filestorage_file(tmp_path: Path) -> None:
    path = tmp_path / "x.yml"
    path.write_text("K1: [1, 2\n")
    with pytest.raises(InputError, match="file: expected an OpenCV FileStorage file"):
        read_stereo_calibration(path)
    with pytest.raises(InputError, match="file: not found"):
        read_stereo_calibration(tmp_path / "none.yml")


@pytest.fixture
def image_pair(tmp_path: Path) -> tuple[Path, Path, Path]:
    calib = rig()
    q = tilted_quad()
    left, right = tmp_path / "L.png", tmp_path / "R.png"
    cv2.imwrite(str(left), render(calib.left, [q])[:, :, ::-1])
    cv2.imwrite(str(right), render(calib.right, [q])[:, :, ::-1])
    write_stereo_calibration(tmp_path / "stereo.yml", calib)
    return left, right, tmp_path / "stereo.yml"


def test_image_pair_reads_rgb(image_pair) -> None:
    left, right, calib = image_pair
    cap = read_stereo_capture(left, right, calib)
    assert cap.left.shape == (480, 640, 3) and cap.left.dtype == np.uint8
    assert cap.left[240, 320, 0] > cap.left[240, 320, 2]  # the red quad stays red (not BGR)


def test_images_of_different_sizes(image_pair, tmp_path: Path) -> None:
    left, right, calib = image_pair
    small = tmp_path / "small.png"
    cv2.imwrite(str(small), cv2.imread(str(right))[:400])
    with pytest.raises(InputError, match=r"small\.png: image size: expected 640x480"):
        read_stereo_capture(left, small, calib)
    cv2.imwrite(str(left), cv2.imread(str(left))[:400])
    cv2.imwrite(str(right), cv2.imread(str(right))[:400])
    with pytest.raises(InputError, match="as in the calibration"):
        read_stereo_capture(left, right, calib)


def test_perceive_cli_on_real_images(image_pair, tmp_path: Path) -> None:
    left, right, calib = image_pair
    out = tmp_path / "p.json"
    runner = CliRunner()
    res = runner.invoke(cli, ["perceive", "--left", str(left), "--right", str(right),
                              "--calib", str(calib), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "backend stereo" in res.output and out.is_file()
    from ega.io.primitives_file import read_primitives

    prims = read_primitives(out)
    assert len(prims) > 50 and prims.contour_count >= 4
    res = runner.invoke(cli, ["perceive", "--left", str(left), "--right", str(right),
                              "--calib", str(tmp_path / "none.yml"), "--out", str(out)])
    assert res.exit_code == 2 and "none.yml: file: not found" in res.output
    res = runner.invoke(cli, ["perceive", "--left", str(left), "--out", str(out)])
    assert res.exit_code == 2 and "missing --right, --calib" in res.output


MIDDLEBURY = """cam0=[1000 0 300.5; 0 1000 240; 0 0 1]
cam1=[1000 0 330.5; 0 1000 240; 0 0 1]
doffs=30
baseline=160.5
width=640
height=480
ndisp=90
vmin=10
"""


def test_middlebury_calib_txt(tmp_path: Path) -> None:
    (tmp_path / "calib.txt").write_text(MIDDLEBURY)
    calib = read_stereo_calibration(tmp_path)  # a folder holding calib.txt
    assert calib.baseline == pytest.approx(0.1605) and calib.left.width == 640
    assert np.allclose(calib.R, np.eye(3)) and np.allclose(calib.T, [-0.1605, 0, 0])
    X = np.array([[0.1, -0.05, 2.0]])  # a point 2 m away: d = f·B/z − doffs
    d = calib.left.project(X)[0, 0] - calib.right.project(X)[0, 0]
    assert d == pytest.approx(1000 * 0.1605 / 2.0 - 30)
    assert calib.depth_range == pytest.approx((160.5 / 120, 160.5 / 30))


MIDDLEBURY_BAD = {
    "no baseline": (lambda t: t.replace("baseline=160.5\n", ""), "baseline: missing"),
    "matrix": (lambda t: t.replace("cam1=[1000 0 330.5;", "cam1=[1000 0;"),
               "cam1: expected a 3x3 camera matrix"),
    "not rectified": (lambda t: t.replace("0 1000 240; 0 0 1]\ndoffs", "0 1000 250; 0 0 1]\ndoffs"),
                      "cam1: expected a rectified pair"),
    "negative": (lambda t: t.replace("baseline=160.5", "baseline=-1"),
                 "baseline: expected a positive number, got '-1'"),
    "not key=value": (lambda t: t + "garbage\n", "line 9: expected key=value"),
}


@pytest.mark.parametrize("case", sorted(MIDDLEBURY_BAD))
def test_bad_middlebury_calib_is_one_input_error(tmp_path: Path, case: str) -> None:
    edit, message = MIDDLEBURY_BAD[case]
    path = tmp_path / "calib.txt"
    path.write_text(edit(MIDDLEBURY))
    with pytest.raises(InputError) as info:
        read_stereo_calibration(path)
    text = str(info.value)
    assert text.startswith(str(path)) and message in text and "\n" not in text
