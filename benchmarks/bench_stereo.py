"""Benchmark: the ``stereo`` backend's time per stage and accuracy against ground truth.

- a synthetic 640 × 480 pair of a known quad at 1 m (``tests/stereo/synthetic.py``), with image
  noise σ = 0, 2, 5 grey levels: distance to the true edges and orientation error;
- simulated box scenes: for every primitive on a box, the true edge point on its left viewing
  ray (closest approach within 3 mm): depth error and orientation error;
- median stage times over ``--repeats`` runs on the default scene, and the ratio of the total
  to the 2 s budget.

    python benchmarks/bench_stereo.py [--repeats 5] [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import numpy as np  # noqa: E402
from stereo.synthetic import edge_errors, render, rig, tilted_quad  # noqa: E402
from stereo.test_sim_scene import _box_edges  # noqa: E402

from ega.specs import Capture  # noqa: E402
from ega.vision_backends.stereo.pipeline import StereoBackend  # noqa: E402

BOX_SCENES = ["default", "single:box_medium@1", "single:box_large@1", "single:box_large@4",
              "single:box_small@4", "single:box_medium@5", "single:box_large@7",
              "single:box_flat@1"]
EDGE_ON = ["single:box_large@2", "single:box_medium@2"]
"""Pose 2 shows a side face edge-on to the rig: the two views' silhouettes come from different
3D edges (a limit of edge stereo, docs/stereo.md); reported apart from the aggregate."""


def synthetic(backend: StereoBackend) -> None:
    calib, quad = rig(), tilted_quad()
    left = render(calib.left, [quad]).astype(float)
    right = render(calib.right, [quad]).astype(float)
    rng = np.random.default_rng(0)
    for sigma in (0.0, 2.0, 5.0):
        noisy = [np.clip(x + rng.normal(0, sigma, x.shape), 0, 255).astype(np.uint8)
                 for x in (left, right)]
        prims = backend.perceive(Capture(noisy[0], noisy[1], calib))
        dist, angle = edge_errors(prims.position, prims.direction, [quad])
        print(f"quad at 1 m, noise {sigma:.0f}: {len(prims)} primitives, {prims.contour_count} "
              f"contours; position median {np.median(dist) * 1e3:.2f} mm, 90% "
              f"{np.percentile(dist, 90) * 1e3:.2f} mm; angle median {np.median(angle):.2f}°, "
              f"90% {np.percentile(angle, 90):.2f}°")


def box_errors(world, capture, prims) -> tuple[np.ndarray, np.ndarray]:
    from scipy.ndimage import maximum_filter

    cam = capture.calibration.left
    T_cw = np.linalg.inv(cam.T_world_camera)
    edges = _box_edges(world)
    geoms = [g for o in world.objects if o.name.startswith("box") for g in o.geom_ids]
    uv = np.round(prims.pixel).astype(int)
    near = maximum_filter(np.isin(capture.segmentation, geoms).astype(np.uint8),
                          5)[uv[:, 1], uv[:, 0]] > 0
    rays, C = cam.rays(prims.pixel), cam.position
    dz, ang = [], []
    for i in np.flatnonzero(near):
        best = None
        for a, b in edges:
            length = np.linalg.norm(b - a)
            u, r, w0 = (b - a) / length, rays[i], C - a
            den = 1.0 - (r @ u) ** 2
            if den < 1e-12:
                continue
            s = ((r @ u) * (u @ w0) - r @ w0) / den
            t = ((u @ w0) - (r @ u) * (r @ w0)) / den
            if not -0.005 <= t <= length + 0.005:
                continue
            gap = np.linalg.norm(C + s * r - (a + t * u))
            cand = (gap, np.degrees(np.arccos(min(1.0, abs(prims.direction[i] @ u)))), a + t * u)
            best = cand if best is None or cand[0] < best[0] else best
        if best is None or best[0] > 0.003:
            continue
        z_true = (T_cw[:3, :3] @ best[2] + T_cw[:3, 3])[2]
        z_est = (T_cw[:3, :3] @ prims.position[i] + T_cw[:3, 3])[2]
        dz.append(z_est - z_true)
        ang.append(best[1])
    return np.asarray(dz), np.asarray(ang)


def simulated(backend: StereoBackend, repeats: int, quick: bool) -> None:
    from ega.sim import build_world, load_scene

    all_dz, all_ang = [], []
    for spec in BOX_SCENES[:2] if quick else BOX_SCENES:
        world = build_world(load_scene(spec))
        capture = world.capture()
        prims = backend.perceive(capture)
        dz, ang = box_errors(world, capture, prims)
        all_dz.append(dz)
        all_ang.append(ang)
        print(f"{spec}: {len(prims)} primitives, {len(dz)} on box edges; |Δz| median "
              f"{np.median(np.abs(dz)) * 1e3:.2f} mm; angle median {np.median(ang):.1f}°")
        world.close()
    dz, ang = np.concatenate(all_dz), np.concatenate(all_ang)
    print(f"all box primitives ({len(dz)}): |Δz| median {np.median(np.abs(dz)) * 1e3:.2f} mm, "
          f"90% {np.percentile(np.abs(dz), 90) * 1e3:.1f} mm; angle median {np.median(ang):.1f}°,"
          f" 75% {np.percentile(ang, 75):.1f}°")
    for spec in [] if quick else EDGE_ON:
        world = build_world(load_scene(spec))
        capture = world.capture()
        dz, ang = box_errors(world, capture, backend.perceive(capture))
        print(f"{spec} (side face edge-on): {len(dz)} on box edges; |Δz| median "
              f"{np.median(np.abs(dz)) * 1e3:.1f} mm; angle median {np.median(ang):.1f}°")
        world.close()
    world = build_world(load_scene("default"))
    capture = world.capture()
    runs = [backend.run(capture).seconds for _ in range(repeats)]
    median = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    total = sum(median.values())
    print("default scene, median of", repeats, "runs [ms]: "
          + ", ".join(f"{k} {v * 1e3:.1f}" for k, v in median.items())
          + f"; total {total * 1e3:.1f} ms = {total / 2.0:.3f} of a 2 s budget")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    backend = StereoBackend()
    synthetic(backend)
    simulated(backend, max(1, args.repeats), args.quick)


if __name__ == "__main__":
    main()
