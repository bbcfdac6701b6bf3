"""``ega calibrate`` on synthetic chessboard pairs rendered with known K, R, T."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ega.calibration.board import calibrate_stereo
from ega.calibration.files import read_stereo_calibration
from ega.cli import cli

from . import boards


@pytest.fixture(scope="module")
def board_folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("boards")
    boards.write_board_pairs(folder, n=10, out_of_view=True)
    return folder


def test_calibration_recovers_the_rig(board_folder: Path) -> None:
    left = sorted(str(p) for p in board_folder.glob("left_*.png"))
    right = sorted(str(p) for p in board_folder.glob("right_*.png"))
    result = calibrate_stereo(left, right, (boards.COLS, boards.ROWS), boards.SQUARE)
    true_baseline = float(np.linalg.norm(boards.T_LR))
    assert result.baseline == pytest.approx(true_baseline, rel=0.01)
    assert max(result.rms_left, result.rms_right, result.rms_stereo) < 0.5
    assert len(result.pairs_used) == 10
    assert [r[0] for r in result.pairs_rejected] == [left[-1]]
    calib = result.calibration
    assert np.allclose(calib.left.K[[0, 1], [0, 1]], boards.K_LEFT[[0, 1], [0, 1]], rtol=0.01)
    assert np.allclose(calib.R, boards.R_LR, atol=2e-3)


def test_calibrate_cli(board_folder: Path, tmp_path: Path) -> None:
    out = tmp_path / "stereo.yml"
    args = ["calibrate", "--left", str(board_folder / "left_*.png"), "--right",
            str(board_folder / "right_*.png"), "--board", "9x6", "--square", "0.03",
            "--out", str(out)]
    runner = CliRunner()
    res = runner.invoke(cli, args)
    assert res.exit_code == 0, res.output
    assert "left_10.png" in res.output and "not found" in res.output
    assert "baseline: 0.120" in res.output and "stereo" in res.output
    res = runner.invoke(cli, [*args, "--json"])
    data = json.loads(res.stdout)
    assert set(data) == {"rms", "baseline", "pairs_used", "pairs_rejected", "per_view",
                         "coverage", "warnings"}
    assert len(data["per_view"]) == 10 and max(v["rms"] for v in data["per_view"]) < 0.5
    assert data["warnings"] == [] and data["coverage"]["left"] >= 0.5  # measured 7 of 9 cells
    assert data["pairs_used"] == 10 and len(data["pairs_rejected"]) == 1
    assert data["rms"]["stereo"] < 0.5
    assert data["baseline"] == pytest.approx(np.linalg.norm(boards.T_LR), rel=0.01)
    calib = read_stereo_calibration(out)
    assert calib.baseline == pytest.approx(data["baseline"])


def test_calibrate_cli_errors(board_folder: Path, tmp_path: Path) -> None:
    runner = CliRunner()
    base = ["calibrate", "--left", str(board_folder / "left_*.png"), "--right",
            str(board_folder / "right_*.png"), "--square", "0.03", "--out",
            str(tmp_path / "s.yml")]
    res = runner.invoke(cli, [*base, "--board", "nine"])
    assert res.exit_code == 2 and "COLSxROWS" in res.output
    res = runner.invoke(cli, [*base, "--board", "7x7"])  # no such board in the images
    assert res.exit_code == 2 and "at least 3 pairs" in res.output
    res = runner.invoke(cli, ["calibrate", "--left", str(tmp_path / "none*.png"), "--right",
                              "x", "--board", "9x6", "--square", "0.03", "--out", "o.yml"])
    assert res.exit_code == 2 and "no file matches" in res.output


def test_a_calibration_that_cannot_be_right_is_refused(board_folder: Path,
                                                       tmp_path: Path) -> None:
    """#13: identical left and right images gave baseline 0.00000 m with exit 0; three copies
    of one view gave 0.297 m (true 0.12). Neither is written now."""
    import shutil

    left = sorted(str(p) for p in board_folder.glob("left_*.png"))[:4]
    right = sorted(str(p) for p in board_folder.glob("right_*.png"))[:4]
    runner = CliRunner()

    def run(lefts: list[str], rights: list[str], out: Path):
        for k, (a, b) in enumerate(zip(lefts, rights, strict=True)):
            shutil.copy(a, tmp_path / f"L{out.stem}_{k}.png")
            shutil.copy(b, tmp_path / f"R{out.stem}_{k}.png")
        return runner.invoke(cli, ["calibrate", "--left", str(tmp_path / f"L{out.stem}_*.png"),
                                   "--right", str(tmp_path / f"R{out.stem}_*.png"), "--board",
                                   "9x6", "--square", "0.03", "--out", str(out)])

    same_camera = run(left, left, tmp_path / "a.yml")
    assert same_camera.exit_code == 2, same_camera.output
    assert "from the same place (baseline 0.00000 m)" in same_camera.output
    copies = run([left[0]] * 3, [right[0]] * 3, tmp_path / "b.yml")
    assert copies.exit_code == 2, copies.output
    assert "at least 3 views of the board in different poses" in copies.output
    assert "show 1" in copies.output
    assert not (tmp_path / "a.yml").exists() and not (tmp_path / "b.yml").exists()


def test_per_view_errors_name_a_displaced_view(board_folder: Path) -> None:
    """Each used pair gets its own reprojection RMS; one whose right image was shifted by
    3 px (a misdetected board) stands out and is named in a warning."""
    import shutil

    import cv2

    left = sorted(str(p) for p in board_folder.glob("left_*.png"))[:10]
    right = sorted(str(p) for p in board_folder.glob("right_*.png"))[:10]
    good = calibrate_stereo(left, right, (boards.COLS, boards.ROWS), boards.SQUARE)
    assert len(good.per_view) == 10 and max(good.per_view) < 0.3 and good.warnings == ()
    moved = board_folder / "moved"
    moved.mkdir(exist_ok=True)
    bad = moved / "right_03.png"
    img = cv2.imread(right[3], cv2.IMREAD_GRAYSCALE)
    cv2.imwrite(str(bad), cv2.warpAffine(img, np.float32([[1, 0, 3], [0, 1, 0]]),
                                         (img.shape[1], img.shape[0]),
                                         borderMode=cv2.BORDER_REPLICATE))
    shutil.copy(left[3], moved / "left_03.png")
    right_bad = right[:3] + [str(bad)] + right[4:]
    result = calibrate_stereo(left, right_bad, (boards.COLS, boards.ROWS), boards.SQUARE)
    worst = int(np.argmax(result.per_view))
    assert result.pairs_used[worst][1] == str(bad)
    assert result.per_view[worst] > 3 * float(np.median(result.per_view))
    assert any(str(bad) in w for w in result.warnings)


def test_a_board_only_in_the_middle_warns_about_coverage(tmp_path: Path) -> None:
    """Ten distinct poses 1.6 m away, all in the image centre: the calibration is made but
    warns that the corners cover few cells of the image (measured 1 of 9)."""
    tex, A = boards.board_texture()
    rng = np.random.default_rng(5)
    centre = np.array([boards.COLS - 1, boards.ROWS - 1, 0]) * boards.SQUARE / 2
    for k in range(10):
        import cv2

        R = cv2.Rodrigues(np.radians(rng.uniform(-25, 25, 3) * [1, 1, 0.5]))[0]
        t = np.array([0.06, 0.0, 1.6]) - R @ centre
        cv2.imwrite(str(tmp_path / f"left_{k:02d}.png"), boards.render_board(
            boards.K_LEFT, R, t, tex, A))
        cv2.imwrite(str(tmp_path / f"right_{k:02d}.png"), boards.render_board(
            boards.K_RIGHT, boards.R_LR @ R, boards.R_LR @ t + boards.T_LR, tex, A))
    args = ["calibrate", "--left", str(tmp_path / "left_*.png"), "--right",
            str(tmp_path / "right_*.png"), "--board", "9x6", "--square", "0.03",
            "--out", str(tmp_path / "stereo.yml")]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    assert "warning: the board covered" in res.output and "of the left image" in res.output
    assert (tmp_path / "stereo.yml").is_file()
