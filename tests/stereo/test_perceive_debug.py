"""``ega perceive --debug-dir`` and ``--json``: both input modes, stereo and oracle backends, and
one-line errors for bad input."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from ega.calibration.files import write_stereo_calibration
from ega.cli import cli
from ega.io.primitives_file import read_primitives

from .synthetic import render, rig, tilted_quad

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
STEREO_STAGES = {"rectify", "dense", "filter", "idim", "primitives2d", "match", "reconstruct",
                 "contours", "refine", "output"}


@pytest.fixture(scope="module")
def pair(tmp_path_factory) -> tuple[Path, Path, Path, np.ndarray]:
    """A synthetic rectified 640 × 480 pair of a tilted red quad, with its stereo.yml."""
    d = tmp_path_factory.mktemp("pair")
    calib, quad = rig(), tilted_quad()
    left_rgb = render(calib.left, [quad])
    cv2.imwrite(str(d / "L.png"), left_rgb[:, :, ::-1])
    cv2.imwrite(str(d / "R.png"), render(calib.right, [quad])[:, :, ::-1])
    write_stereo_calibration(d / "stereo.yml", calib)
    return d / "L.png", d / "R.png", d / "stereo.yml", left_rgb


def _image_args(pair) -> list[str]:
    left, right, calib, _ = pair
    return ["perceive", "--left", str(left), "--right", str(right), "--calib", str(calib)]


def _read_png(path: Path, shape: tuple[int, int, int]) -> np.ndarray:
    assert path.read_bytes()[:8] == PNG_MAGIC, f"{path} is not a PNG"
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert img is not None and img.shape == shape, (path, None if img is None else img.shape)
    return img


def _drawn_pixels(img: np.ndarray, background_bgr: np.ndarray) -> int:
    """Pixels that differ clearly from the dimmed input image the drawing starts from."""
    dimmed = (background_bgr.astype(np.float32) * 0.6).astype(np.int16)
    return int((np.abs(img.astype(np.int16) - dimmed).max(axis=2) > 40).sum())


def test_stereo_debug_images_from_real_images(pair, tmp_path: Path) -> None:
    debug = tmp_path / "debug" / "nested"
    out = tmp_path / "p.json"
    res = CliRunner().invoke(cli, [*_image_args(pair), "--out", str(out), "--debug-dir",
                                   str(debug)])
    assert res.exit_code == 0, res.output
    assert "debug images:" in res.output and "filter" in res.output  # stage times printed
    bgr = pair[3][:, :, ::-1]
    prims = _read_png(debug / "primitives.png", (480, 640, 3))
    contours = _read_png(debug / "contours.png", (480, 640, 3))
    matches = _read_png(debug / "matches.png", (480, 1280, 3))
    n = len(read_primitives(out))
    assert n > 50
    assert _drawn_pixels(prims, bgr) > 3 * n  # a ±3 px segment per 2D primitive
    assert _drawn_pixels(contours, bgr) > 3 * n
    assert _drawn_pixels(matches[:, :640], bgr) > n and _drawn_pixels(matches[:, 640:], bgr) > n
    # orientation colours: the quad's four edge directions give several distinct hues
    hsv = cv2.cvtColor(prims, cv2.COLOR_BGR2HSV)
    vivid = (hsv[..., 1] > 200) & (hsv[..., 2] > 150)
    hues = np.unique(hsv[..., 0][vivid] // 10)
    assert len(hues) >= 3


def test_json_schema(pair, tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    res = CliRunner().invoke(cli, [*_image_args(pair), "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert {"primitives", "contours", "seconds"} <= set(data)
    prims = read_primitives(out)
    assert data["primitives"] == len(prims) and data["contours"] == prims.contour_count
    assert isinstance(data["primitives"], int) and isinstance(data["contours"], int)
    assert set(data["seconds"]) == STEREO_STAGES
    assert all(isinstance(v, float) and v >= 0 for v in data["seconds"].values())
    assert data["debug_images"] == []


def test_json_with_debug_dir(pair, tmp_path: Path) -> None:
    res = CliRunner().invoke(cli, [*_image_args(pair), "--out", str(tmp_path / "p.json"),
                                   "--json", "--debug-dir", str(tmp_path / "d")])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert set(data["seconds"]) == STEREO_STAGES | {"debug"}
    assert sorted(Path(p).name for p in data["debug_images"]) == \
        ["contours.png", "matches.png", "primitives.png"]


@pytest.mark.parametrize("bad", ["file", "under-file"])
def test_bad_debug_dir_is_one_line(pair, tmp_path: Path, bad: str) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    target = blocker if bad == "file" else blocker / "sub"
    res = CliRunner().invoke(cli, [*_image_args(pair), "--out", str(tmp_path / "p.json"),
                                   "--debug-dir", str(target)])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ega: error: ") and "--debug-dir" in lines[0]
    assert not (tmp_path / "p.json").exists()  # failed before perceiving


def test_bad_image_with_debug_dir_is_one_line(pair, tmp_path: Path) -> None:
    left, _, calib, _ = pair
    junk = tmp_path / "junk.png"
    junk.write_text("not an image")
    res = CliRunner().invoke(cli, ["perceive", "--left", str(left), "--right", str(junk),
                                   "--calib", str(calib), "--out", str(tmp_path / "p.json"),
                                   "--debug-dir", str(tmp_path / "d"), "--json"])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "junk.png: file: expected an image" in lines[0]
    assert not (tmp_path / "d").exists()


try:
    import ega.sim  # noqa: F401

    HAS_SIM = True
except ImportError:  # no MuJoCo
    HAS_SIM = False
needs_sim = pytest.mark.skipif(not HAS_SIM, reason="ega.sim not available")


def _scene_or_skip(args: list[str]):
    res = CliRunner().invoke(cli, args)
    if res.exit_code != 0 and "render" in res.output.lower():
        pytest.skip(f"cannot render the simulated scene: {res.output}")
    return res


@needs_sim
def test_oracle_debug_images_from_a_scene(tmp_path: Path) -> None:
    out, debug = tmp_path / "o.json", tmp_path / "d"
    res = _scene_or_skip(["perceive", "--scene", "single:box_large", "--backend", "oracle",
                          "--out", str(out), "--debug-dir", str(debug), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["primitives"] == len(read_primitives(out)) > 50
    assert {"edges", "visibility", "contours", "colours", "debug"} <= set(data["seconds"])
    names = sorted(p.name for p in debug.iterdir())
    assert names == ["contours.png", "primitives.png"]  # no matches without stereo
    for name in names:
        img = _read_png(debug / name, (480, 640, 3))
        vivid = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)[..., 1] > 200
        assert vivid.sum() > data["primitives"]  # drawn on a dimmed grey-and-red scene


@needs_sim
def test_stereo_backend_on_a_scene_with_json(tmp_path: Path) -> None:
    out, debug = tmp_path / "s.json", tmp_path / "d"
    res = _scene_or_skip(["perceive", "--scene", "single:box_large", "--backend", "stereo",
                          "--out", str(out), "--debug-dir", str(debug), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["primitives"] > 20 and data["contours"] >= 2
    assert set(data["seconds"]) == STEREO_STAGES | {"debug"}
    assert (debug / "matches.png").is_file()
    text = CliRunner().invoke(cli, ["perceive", "--scene", "single:box_large", "--backend",
                                    "stereo", "--out", str(out)])
    assert text.exit_code == 0 and "perceive [s]: rectify" in text.output
