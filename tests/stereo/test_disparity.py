"""Edge primitives against a true disparity map (``ega.calibration.disparity``, ``ega perceive
--truth-disparity``), and what the grain texture gives the dense matcher."""

from __future__ import annotations

import dataclasses
import json

import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from ega.calibration.disparity import errors_at, read_disparity
from ega.errors import InputError


def _write_pfm(path, image: np.ndarray) -> None:
    h, w = image.shape
    with open(path, "wb") as f:
        f.write(b"Pf\n" + f"{w} {h}\n-1.0\n".encode())
        f.write(np.ascontiguousarray(image[::-1], dtype="<f4").tobytes())


def test_truth_files_read_alike(tmp_path) -> None:
    truth = np.array([[10.0, 20.5, 0.0], [np.inf, 7.25, 3.0]], dtype=np.float32)
    _write_pfm(tmp_path / "d.pfm", truth)
    cv2.imwrite(str(tmp_path / "d.png"), np.rint(np.nan_to_num(truth, posinf=0) * 256)
                .astype(np.uint16))
    np.save(tmp_path / "d.npy", truth)
    expected = np.where(np.isfinite(truth) & (truth > 0), truth, np.nan)
    for name, scale in (("d.pfm", 1.0), ("d.png", 256.0), ("d.npy", 1.0)):
        got = read_disparity(tmp_path / name, scale)
        np.testing.assert_allclose(got, expected, equal_nan=True, atol=1 / 256)
    (tmp_path / "d.txt").write_text("1 2 3")
    with pytest.raises(InputError, match="expected .pfm, .png or .npy"):
        read_disparity(tmp_path / "d.txt")
    (tmp_path / "bad.pfm").write_bytes(b"P6\n1 1\n255\n")
    with pytest.raises(InputError, match="header"):
        read_disparity(tmp_path / "bad.pfm")


def test_errors_at_nearest_pixel_and_best_of_3x3() -> None:
    truth = np.full((5, 5), 10.0, dtype=np.float32)
    truth[:, 3:] = 20.0  # a depth jump between columns 2 and 3
    truth[0, 0] = np.nan
    pixels = np.array([[1.0, 2.0], [2.0, 2.0], [1.0, 1.0], [0.0, 0.0], [9.0, 9.0]])
    disparity = np.array([10.5, 19.8, 13.0, 10.0, 10.0])
    e = errors_at(pixels, disparity, truth)
    # (0, 0) has no truth and (9, 9) is outside: 3 of 5 counted
    assert (e.count, e.total) == (3, 5)
    assert e.within == pytest.approx(1 / 3)  # only 10.5 at (1, 2); 19.8 at a 10 pixel
    # around: (0, 0) has truth beside it, so 4 count; 19.8 is right one pixel over
    assert e.within_3x3 == pytest.approx(3 / 4)
    assert e.median == pytest.approx(3.0)


sim = pytest.importorskip("ega.sim")


@pytest.fixture(scope="module")
def rendered_pairs(tmp_path_factory) -> dict[str, object]:
    """The default scene rendered textured and flat, with its exact disparity f·B/z."""
    from ega.calibration.files import write_stereo_calibration

    out = {}
    for look in ("textured", "flat"):
        try:
            world = sim.build_world(dataclasses.replace(sim.load_scene("default"), look=look))
            cap = world.capture()
        except Exception as exc:  # no offscreen GL on this machine
            pytest.skip(f"cannot render the simulated scene: {exc}")
        world.close()
        d = tmp_path_factory.mktemp(look)
        cv2.imwrite(str(d / "left.png"), cap.left[:, :, ::-1])
        cv2.imwrite(str(d / "right.png"), cap.right[:, :, ::-1])
        write_stereo_calibration(d / "stereo.yml", cap.calibration)
        f = cap.calibration.left.K[0, 0]
        np.save(d / "disp.npy", (f * cap.calibration.baseline / cap.depth).astype(np.float32))
        out[look] = d
    return out


def _perceive(d) -> dict:
    from ega.cli import cli

    result = CliRunner().invoke(cli, [
        "perceive", "--left", str(d / "left.png"), "--right", str(d / "right.png"),
        "--calib", str(d / "stereo.yml"), "--truth-disparity", str(d / "disp.npy"),
        "--out", str(d / "p.json"), "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_primitives_match_the_true_disparity(rendered_pairs) -> None:
    """Measured on the textured default scene (docs/stereo.md): 897 primitives, 93.9 % within
    1 px of the truth, median 0.17 px (3×3: 98.0 %, 0.05 px); OpenCV's SGBM at Canny edges
    80.2 % (3×3: 98.3 %). The noise threshold from the sensor's noise keeps the texture's
    edges: with the median-amplitude model (``idim.noise=median``) 197 primitives, 82.7 %."""
    doc = _perceive(rendered_pairs["textured"])
    ours, sgbm = doc["truth"]["primitives"], doc["truth"]["sgbm_canny"]
    assert ours["count"] == doc["primitives"] >= 750
    assert ours["within"] >= 0.88 and ours["median"] <= 0.3
    assert ours["within_3x3"] >= 0.9 and ours["median_3x3"] <= 0.3
    assert sgbm["count"] > 500 and sgbm["within_3x3"] >= 0.9


def test_sensor_noise_threshold_does_not_flood_flat_images(rendered_pairs) -> None:
    """On flat colours, noiseless and with σ = 3 grey levels of noise added, the sensor-noise
    threshold gives about as many primitives as the median-amplitude model (measured: 203 and
    202 noiseless, 217 and 192 with the noise; 3×3 within 1 px 93.6 % and 89.4 %)."""
    from ega.calibration.disparity import primitive_disparity_errors
    from ega.io.images import read_stereo_capture
    from ega.vision_backends.stereo.pipeline import StereoBackend

    d = rendered_pairs["flat"]
    cap = read_stereo_capture(d / "left.png", d / "right.png", d / "stereo.yml")
    truth = read_disparity(d / "disp.npy")
    rng = np.random.default_rng(0)

    def noisy(img: np.ndarray) -> np.ndarray:
        return np.clip(np.rint(img + rng.normal(0.0, 3.0, img.shape)), 0, 255).astype(np.uint8)

    for c in (cap, dataclasses.replace(cap, left=noisy(cap.left), right=noisy(cap.right))):
        counts = {}
        for model in ("sensor", "median"):
            prims = StereoBackend().with_options({"idim.noise": model}).perceive(c)
            counts[model] = len(prims)
            if model == "sensor":
                errors = primitive_disparity_errors(prims, c.calibration, truth)
                assert errors.within_3x3 >= 0.85
        assert counts["median"] >= 100
        assert counts["sensor"] <= 1.3 * counts["median"]


def test_grain_gives_the_dense_matcher_the_faces(rendered_pairs) -> None:
    """Flat colours leave the faces to the row-gap fill; with the grain SGBM matches them
    (measured: 3 % of the pixels have a depth flat, 70 % textured)."""
    from ega.io.images import read_stereo_capture
    from ega.vision_backends.stereo.pipeline import StereoBackend

    cover = {}
    for look, d in rendered_pairs.items():
        cap = read_stereo_capture(d / "left.png", d / "right.png", d / "stereo.yml")
        depth = StereoBackend().perceive(cap).surface.depth
        cover[look] = float(np.isfinite(depth).mean())
    assert cover["flat"] < 0.15 and cover["textured"] > 0.5


def test_from_dense_puts_unmatched_edges_on_the_dense_surface() -> None:
    """A left primitive on a plane at 1 m whose dense disparity is f·B/z takes that depth,
    a direction along its image tangent, and is dropped across a depth jump."""
    from ega.vision_backends.stereo.extract import Primitives2D
    from ega.vision_backends.stereo.reconstruct import from_dense

    f, B, z = 500.0, 0.1, 1.0
    P1 = np.array([[f, 0, 320, 0], [0, f, 240, 0], [0, 0, 1, 0]], float)
    n = 3
    zeros3 = np.zeros((n, 3))
    pl = Primitives2D(uv=np.array([[300.0, 200.0], [100.0, 100.0], [400.0, 300.0]]),
                      theta=np.zeros(n), phase=np.zeros(n), amplitude=np.ones(n),
                      idim=zeros3, color_left=zeros3, color_middle=zeros3, color_right=zeros3,
                      color_confidence=zeros3, confidence=np.ones(n))
    disparity = np.full((480, 640), f * B / z, np.float32)
    spread = np.zeros_like(disparity)
    spread[290:310, 390:410] = 5.0  # the third lies on a depth jump
    rec = from_dense(P1, pl, np.arange(n), disparity, spread, f, B, (0.2, 5.0))
    assert rec.source[:, 0].tolist() == [0, 1] and (rec.source[:, 1] == -1).all()
    np.testing.assert_allclose(rec.position[:, 2], z)
    np.testing.assert_allclose(rec.position[0], [(300 - 320) / f, (200 - 240) / f, 1.0])
    np.testing.assert_allclose(rec.direction, [[1.0, 0.0, 0.0]] * 2, atol=1e-9)


def test_dense_depth_fills_in_the_edges_the_matcher_leaves(rendered_pairs) -> None:
    """Edges near the rows (which the edge matcher cannot match) and unresolved rivals take
    the dense depth: more primitives at the same accuracy (measured on the textured default
    scene: 124 → 154 primitives; 3×3 within 1 px 97.6 → 98.1 %)."""
    from ega.calibration.disparity import primitive_disparity_errors
    from ega.io.images import read_stereo_capture
    from ega.vision_backends.stereo.params import parse_options
    from ega.vision_backends.stereo.pipeline import StereoBackend

    d = rendered_pairs["textured"]
    cap = read_stereo_capture(d / "left.png", d / "right.png", d / "stereo.yml")
    truth = read_disparity(d / "disp.npy")
    stats = {}
    for on in ("true", "false"):
        backend = StereoBackend(parse_options(StereoBackend().params,
                                              {"recon.from_dense": on}))
        prims = backend.perceive(cap)
        stats[on] = (len(prims), primitive_disparity_errors(prims, cap.calibration, truth))
    assert stats["true"][0] >= 1.15 * stats["false"][0]
    assert stats["true"][1].within_3x3 >= stats["false"][1].within_3x3 - 0.02
    assert stats["true"][1].within_3x3 >= 0.9


def test_edge_matches_near_the_rows_yield_to_an_unambiguous_dense_depth() -> None:
    """An edge 10° off the rows has a disparity 5.8× as uncertain as its position: where the
    dense depth is measured and not across a jump, that one is used; a steep edge, and a
    near-row edge with no dense depth or on a jump, keep their own match."""
    from ega.vision_backends.stereo.extract import Primitives2D
    from ega.vision_backends.stereo.reconstruct import Primitives3D, yield_to_dense

    n = 4
    zeros3 = np.zeros((n, 3))
    uv = np.array([[100.0, 100.0], [200.0, 100.0], [300.0, 100.0], [400.0, 100.0]])
    theta = np.radians([10.0, 60.0, 10.0, 170.0])  # near the rows, steep, near, near (-10°)
    pl = Primitives2D(uv=uv, theta=theta, phase=np.zeros(n), amplitude=np.ones(n),
                      idim=zeros3, color_left=zeros3, color_middle=zeros3, color_right=zeros3,
                      color_confidence=zeros3, confidence=np.ones(n))
    m = n
    rec = Primitives3D(position=np.zeros((m, 3)), direction=np.zeros((m, 3)),
                       phase=np.zeros(m), color_left=np.zeros((m, 3)),
                       color_middle=np.zeros((m, 3)), color_right=np.zeros((m, 3)),
                       color_confidence=np.zeros((m, 3)), position_cov=np.zeros((m, 3, 3)),
                       direction_cov=np.zeros((m, 3, 3)), confidence=np.ones(m),
                       source=np.array([[0, 5], [1, 6], [2, 7], [3, 8]]))
    disparity = np.full((480, 640), 50.0, np.float32)
    disparity[95:105, 295:305] = np.nan  # no dense depth at the third
    spread = np.zeros_like(disparity)
    spread[95:105, 395:405] = 4.0  # the fourth lies on a jump
    assert yield_to_dense(rec, pl, disparity, spread).tolist() == [True, False, False, False]


def test_near_row_edges_on_the_dense_depth_are_more_accurate(rendered_pairs) -> None:
    """Measured on the textured default scene (docs/stereo.md): the same 897 primitives,
    within 1 px 92.4 → 93.9 %, median 0.18 → 0.17 px."""
    from ega.calibration.disparity import primitive_disparity_errors
    from ega.io.images import read_stereo_capture
    from ega.vision_backends.stereo.pipeline import StereoBackend

    d = rendered_pairs["textured"]
    cap = read_stereo_capture(d / "left.png", d / "right.png", d / "stereo.yml")
    truth = read_disparity(d / "disp.npy")
    errors = {}
    for angle in ("0", "20deg"):
        prims = StereoBackend().with_options({"recon.dense_below_angle": angle}).perceive(cap)
        errors[angle] = (len(prims), primitive_disparity_errors(prims, cap.calibration, truth))
    assert errors["20deg"][0] == errors["0"][0]
    assert errors["20deg"][1].within >= errors["0"][1].within + 0.005
