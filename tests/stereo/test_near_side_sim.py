"""The near-side match of edges at depth jumps, on the rendered (textured) default scene.

Measured (docs/stereo.md): the oracle's primitives with a stereo primitive within 5 mm go from
50 % without the near-side match to 68 % with it, and 96 % of the primitives it adds lie
within 5 mm of the rendered surface (median 0.1 mm).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

sim = pytest.importorskip("ega.sim")
pytest.importorskip("mujoco")

from ega.vision_backends.oracle import make_backend  # noqa: E402
from ega.vision_backends.stereo.params import parse_options  # noqa: E402
from ega.vision_backends.stereo.pipeline import StereoBackend  # noqa: E402


@pytest.fixture(scope="module")
def capture():
    """The default scene as the rx60_parallel sees it (its rig, 1024 × 768)."""
    from ega.execution import robot_world
    from ega.plugins.manager import get_plugin_manager

    embodiment = get_plugin_manager().embodiments.get("rx60_parallel").factory()
    try:
        world, _ = robot_world(embodiment, "default", seed=0)
        cap = world.capture()
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"cannot render the simulated scene: {exc}")
    world.close()
    return cap, np.asarray(embodiment.workspace, float)


def _surface_error(cap, position: np.ndarray, pixel: np.ndarray) -> np.ndarray:
    """|z − the nearest rendered depth within ±3 px of the primitive's pixel| [m]."""
    T = cap.calibration.left.T_world_camera
    z = ((position - T[:3, 3]) @ T[:3, :3])[:, 2]
    h, w = cap.depth.shape
    u = np.clip(np.rint(pixel[:, 0]).astype(int), 3, w - 4)
    v = np.clip(np.rint(pixel[:, 1]).astype(int), 3, h - 4)
    window = np.stack([cap.depth[v + dv, u + du] for dv in range(-3, 4)
                       for du in range(-3, 4)], axis=1)
    return np.min(np.abs(window - z[:, None]), axis=1)


def test_near_side_recovers_the_silhouettes(capture) -> None:
    """Against the oracle's primitives in the region of interest."""
    capture, roi = capture
    oracle = make_backend().perceive(capture)
    inside = np.all((oracle.position >= roi[0]) & (oracle.position <= roi[1]), axis=1)
    cover, added_error = {}, None
    for near_side in ("false", "true"):
        backend = StereoBackend(parse_options(StereoBackend().params,
                                              {"recon.near_side": near_side}))
        result = backend.run(capture)
        prims = result.primitives
        cover[near_side] = float(np.mean(
            cKDTree(prims.position).query(oracle.position[inside])[0] <= 0.005))
        if near_side == "true":
            unmatched = result.reconstructed.source[:, 1] < 0  # dense and near-side depths
            added_error = _surface_error(capture, prims.position[unmatched],
                                         prims.pixel[unmatched])
    assert cover["true"] >= cover["false"] + 0.1
    assert added_error is not None and len(added_error) > 100
    assert np.mean(added_error <= 0.005) >= 0.85
    assert np.median(added_error) <= 0.002
