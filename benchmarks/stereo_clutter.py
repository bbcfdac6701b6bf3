"""Benchmark: what the ``stereo`` backend sees of a pile, against the oracle, stage by stage.

For each scene (as ``rx60_parallel`` sees it, its rig and region of interest) and each set of
stereo options, the oracle's primitives in the region of interest (the true edges) are
followed through the stereo pipeline: how many have a left-image 2D primitive within 2 px,
a reconstructed one within 2 px, one in a contour within 2 px, and a 3D stereo primitive
within 5 mm. Then the EGA 1 hypotheses of the stereo primitives in the region: how many have
room in the stereo backend's own planning world and in the exact one (the oracle's, same
capture), and how many in both.

    python benchmarks/stereo_clutter.py [--scenes pile:13001,pile:13002] \
        [--options 'filter.channels=luminance recon.near_side=false' --options '']

Each ``--options`` is one configuration (space-separated ``SECTION.FIELD=VALUE``; '' for the
defaults); the first is the baseline the others' EGA 1 counts are divided by.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from ega.behaviour.exploration import planning_filter, surfaces_of  # noqa: E402
from ega.execution import robot_world  # noqa: E402
from ega.geometry.params import EgaParams  # noqa: E402
from ega.grasping.grasp_sources import make_grasp_source  # noqa: E402
from ega.plugins.manager import get_plugin_manager  # noqa: E402
from ega.robot.clearance import has_room  # noqa: E402
from ega.robot.filters import FilterParams, in_box  # noqa: E402
from ega.sim.embodiment import kinematics_at  # noqa: E402
from ega.vision_backends.stereo.params import parse_options  # noqa: E402
from ega.vision_backends.stereo.pipeline import StereoBackend  # noqa: E402

EMBODIMENT = "rx60_parallel"
MIN_CLEARANCE = 0.006  # EgaParams.encompass_min_clearance, the room check's contact radius


def _within(points: np.ndarray, targets: np.ndarray, radius: float) -> float:
    """Fraction of ``targets`` with one of ``points`` within ``radius``."""
    if len(points) == 0 or len(targets) == 0:
        return 0.0
    return float(np.mean(cKDTree(points).query(targets)[0] <= radius))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="pile:13001,pile:13002,pile:13004,pile:13005")
    ap.add_argument("--options", action="append",
                    help="one configuration of stereo options (repeatable)")
    args = ap.parse_args()
    configs = args.options or ["filter.channels=luminance recon.near_side=false",
                               "recon.near_side=false", ""]
    manager = get_plugin_manager()
    embodiment = manager.embodiments.get(EMBODIMENT).factory()
    caps = embodiment.capabilities
    roi = np.asarray(embodiment.workspace, float)
    oracle = manager.vision_backends.get("oracle").factory()
    source = make_grasp_source("ega", embodiment, EgaParams.for_hand(caps), 0)
    totals = {c: np.zeros(3, dtype=np.int64) for c in configs}
    width = max(len(c or "(defaults)") for c in configs)
    print(f"{'scene':12s} {'options':{width}s}   2D  recon contour  3D≤5mm   prims  seconds")
    for scene in args.scenes.split(","):
        world, _ = robot_world(embodiment, scene, seed=0)
        capture = world.capture()
        truth = oracle.perceive(capture)
        inside = np.all((truth.position >= roi[0]) & (truth.position <= roi[1]), axis=1)
        true_px = truth.pixel[inside & np.all(np.isfinite(truth.pixel), axis=1)]
        exact = planning_filter("surfaces", truth, embodiment, kinematics_at(embodiment),
                                surfaces_of(world), FilterParams()).occupancy
        for config in configs:
            options = dict(item.split("=", 1) for item in config.split())
            backend = StereoBackend(parse_options(StereoBackend().params, options))
            t0 = time.perf_counter()
            result = backend.run(capture)
            seconds = time.perf_counter() - t0
            prims = result.primitives
            rec_uv = result.left.uv[result.reconstructed.source[:, 0]]
            members = (np.concatenate(prims.contours) if prims.contours
                       else np.zeros(0, dtype=np.int64))
            own = planning_filter("surfaces", prims, embodiment, kinematics_at(embodiment),
                                  surfaces_of(world), FilterParams()).occupancy
            grasps = source.propose(capture, prims).grasps
            grasps = grasps.take(np.flatnonzero((grasps.ega == 1)
                                                & in_box(grasps.tcp[:, :3, 3], roi)))
            in_own = has_room(grasps, own, prims, caps.grasp_depth, MIN_CLEARANCE)
            in_exact = has_room(grasps, exact, prims, caps.grasp_depth, MIN_CLEARANCE)
            counts = np.array([len(grasps), int(in_own.sum()), int((in_own & in_exact).sum())])
            totals[config] += counts
            found = (_within(result.left.uv, true_px, 2), _within(rec_uv, true_px, 2),
                     _within(rec_uv[members], true_px, 2),
                     _within(prims.position, truth.position[inside], 0.005))
            print(f"{scene:12s} {config or '(defaults)':{width}s} {found[0]:4.0%}  {found[1]:5.0%}"
                  f"  {found[2]:5.0%}  {found[3]:6.0%}"
                  f"  {len(prims):6d}  {seconds:6.2f}")
        world.close()
    print("\nEGA 1 in the region of interest: all / with room in the stereo map / also in the "
          "exact map (× the first configuration)")
    base = max(int(totals[configs[0]][2]), 1)
    for config in configs:
        n, a, b = totals[config]
        print(f"  {config or '(defaults)':{width}s} {n:6d} {a:6d} {b:6d}  ({b / base:.1f}×)")


if __name__ == "__main__":
    main()
