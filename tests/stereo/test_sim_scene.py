"""The stereo backend on the simulator's default scene, against its ground truth."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import maximum_filter, minimum_filter

from .synthetic import point_segment_distance

sim = pytest.importorskip("ega.sim")
mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def scene_run():
    from ega.vision_backends.stereo.pipeline import StereoBackend

    try:
        world = sim.build_world(sim.load_scene("default"))
        capture = world.capture()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"cannot render the simulated scene: {exc}")
    result = StereoBackend().run(capture)
    yield world, capture, result
    world.close()


def _box_edges(world) -> list[tuple[np.ndarray, np.ndarray]]:
    m, d = world.model, world.data
    edges = []
    for obj in world.objects:
        if obj.name.startswith("box"):
            for g in obj.geom_ids:
                c, R, h = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
                for ax in range(3):
                    o1, o2 = [a for a in range(3) if a != ax]
                    for s1 in (-1, 1):
                        for s2 in (-1, 1):
                            off = np.zeros(3)
                            off[o1], off[o2] = s1 * h[o1], s2 * h[o2]
                            a, b = off.copy(), off.copy()
                            a[ax], b[ax] = -h[ax], h[ax]
                            edges.append((c + R @ a, c + R @ b))
    return edges


def _image_distance(pixels: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) distance of ``pixels`` (N, 2) from the image segment a–b [px]."""
    ab = b - a
    t = np.clip(((pixels - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(pixels - (a + t[:, None] * ab), axis=1)


def test_box_edges_within_millimetres(scene_run) -> None:
    """The primitives on the box's edges in the image (within 5 px of its pixels and 3 px of
    an edge's projection — the grain texture of its faces gives primitives on the faces too,
    which lie on the face, not on an edge) are within millimetres of the 3D edges."""
    world, capture, res = scene_run
    prims = res.primitives
    box_geoms = [g for o in world.objects if o.name.startswith("box") for g in o.geom_ids]
    assert box_geoms
    uv = np.round(prims.pixel).astype(int)
    near_box = maximum_filter(np.isin(capture.segmentation, box_geoms).astype(np.uint8),
                              5)[uv[:, 1], uv[:, 0]] > 0
    edges = _box_edges(world)
    cam = capture.calibration.left
    in_image = np.stack([_image_distance(prims.pixel, cam.project(a[None])[0],
                                         cam.project(b[None])[0]) for a, b in edges], axis=1)
    on_edge = near_box & (in_image.min(axis=1) < 3.0)
    dist = np.stack([point_segment_distance(prims.position, a, b) for a, b in edges], axis=1)
    err = dist.min(axis=1)[on_edge]
    assert len(err) >= 15
    assert np.median(err) < 4e-3  # measured 2.4 mm (docs/stereo.md)
    assert np.mean(err < 0.01) > 0.85


def test_depth_agrees_with_ground_truth(scene_run) -> None:
    _, capture, res = scene_run
    prims = res.primitives
    assert len(prims) > 100 and prims.contour_count >= 5
    cam = capture.calibration.left
    T_cw = np.linalg.inv(cam.T_world_camera)
    z = (prims.position @ T_cw[:3, :3].T + T_cw[:3, 3])[:, 2]
    uv = np.round(prims.pixel).astype(int)
    lo = minimum_filter(capture.depth, 5)[uv[:, 1], uv[:, 0]]
    hi = maximum_filter(capture.depth, 5)[uv[:, 1], uv[:, 0]]
    outside = np.maximum(lo - z, 0) + np.maximum(z - hi, 0)
    assert np.mean(outside < 0.01) > 0.9


def test_backend_is_registered() -> None:
    from ega.plugins.manager import get_plugin_manager, reset_plugin_manager

    reset_plugin_manager()
    spec = get_plugin_manager().vision_backends.get("stereo")
    backend = spec.factory()
    assert backend.name == "stereo"


def test_rendered_files_give_the_same_primitives(scene_run, tmp_path) -> None:
    """``ega scene render`` output read back through ``--left/--right/--calib`` (stereo.yml with
    T_world_left) gives exactly the in-memory result."""
    from click.testing import CliRunner

    from ega.cli import cli
    from ega.io.primitives_file import read_primitives

    _, _, res = scene_run
    runner = CliRunner()
    out = runner.invoke(cli, ["scene", "render", "default", "--out", str(tmp_path)])
    if out.exit_code != 0:
        pytest.skip(f"ega scene render failed: {out.output}")
    out = runner.invoke(cli, ["perceive", "--left", str(tmp_path / "left.png"), "--right",
                              str(tmp_path / "right.png"), "--calib",
                              str(tmp_path / "stereo.yml"), "--out", str(tmp_path / "p.json")])
    assert out.exit_code == 0, out.output
    prims = read_primitives(tmp_path / "p.json")
    assert len(prims) == len(res.primitives)
    assert np.allclose(prims.position, res.primitives.position, atol=1e-9)
    assert np.allclose(prims.camera_position, res.primitives.camera_position)
