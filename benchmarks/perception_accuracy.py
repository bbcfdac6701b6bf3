"""Benchmark: accuracy of the ``stereo`` backend against the simulator's true edges, by distance
band, and the agreement of its grasp hypotheses with the oracle's.

For every scene (single objects in several poses, ``default``, a clutter scene), each seen with
the rig at 0.85, 1.0 and 1.2 times its usual distance (≈ 0.85, 1.0, 1.2 m), every stereo
primitive is compared with the nearest true edge (the oracle, noise off, sampled every 1 mm;
``ega.bench.edge_errors``): 3D distance, axial orientation error, and the
distance of the true point from the left camera for the band. Hypothesis agreement
(``ega.bench.agreement``): the fraction of the top-20 stereo hypotheses
(verticality ranking) that have an oracle hypothesis (default oracle: 5 mm spacing, noise off)
of the same EGA type with the TCP within 1.5 cm and 15°, and vice versa.

    python benchmarks/perception_accuracy.py [--quick] [--look textured|flat] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from ega.bench.agreement import (  # noqa: E402
    Agreement,
    agreement,
    ranked_hypotheses,
    stereo_visible,
)
from ega.bench.edge_errors import (  # noqa: E402
    BandStats,
    EdgeErrors,
    by_band,
    capture_errors,
    with_rig_distance,
)
from ega.vision_backends.stereo.pipeline import StereoBackend  # noqa: E402

SCENES = ["single:box_large@1", "single:box_medium@4", "single:box_small@5", "single:can@1",
          "single:cup@0", "single:mug@4", "default", "clutter:8"]
QUICK_SCENES = ["single:box_large@1", "default"]
FACTORS = (0.85, 1.0, 1.2)


def _row(name: str, stats: BandStats) -> str:
    if stats.count == 0:
        return f"{name:<34} {0:>5}"
    return (f"{name:<34} {stats.count:>5} {stats.median_position * 1e3:>8.2f} "
            f"{stats.p90_position * 1e3:>8.2f} {math.degrees(stats.median_angle):>8.1f} "
            f"{100 * stats.within:>7.1f}")


def _pooled(items: list[Agreement], forward: bool) -> float:
    """Matched fraction over all scenes' top-k lists pooled."""
    num = den = 0.0
    for a in items:
        n = min(a.k, a.count_a if forward else a.count_b)
        frac = a.a_in_b if forward else a.b_in_a
        if n:
            num += frac * n
            den += n
    return num / den if den else math.nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two scenes at one distance")
    parser.add_argument("--json", help="also write the numbers to this JSON file")
    parser.add_argument("--look", choices=("textured", "flat"), default="textured",
                        help="simulated surfaces; with the grain (textured) the stereo "
                             "primitives on texture edges count as errors (they are on faces, "
                             "not on object edges)")
    args = parser.parse_args()
    from ega.sim import build_world, load_scene
    from ega.vision_backends.oracle import make_backend

    scenes = QUICK_SCENES if args.quick else SCENES
    factors = (1.0,) if args.quick else FACTORS
    stereo, oracle = StereoBackend(), make_backend()
    errors: list[EdgeErrors] = []
    agreements: list[Agreement] = []
    visible_agreements: list[Agreement] = []
    rows = []
    t0 = time.perf_counter()
    header = (f"{'scene':<34} {'prims':>5} {'med mm':>8} {'p90 mm':>8} {'med deg':>8} "
              f"{'<5mm %':>7}  stereo→oracle  oracle→stereo")
    print(header)
    for spec in scenes:
        for factor in factors:
            scene = with_rig_distance(replace(load_scene(spec), look=args.look), factor)
            world = build_world(scene)
            capture = world.capture()
            prims = stereo.perceive(capture)
            err = capture_errors(capture, prims)
            truth = oracle.perceive(capture)
            mine = ranked_hypotheses(prims)
            agree = agreement(mine, ranked_hypotheses(truth))
            visible = agreement(mine, ranked_hypotheses(stereo_visible(truth, capture)))
            world.close()
            errors.append(err)
            agreements.append(agree)
            visible_agreements.append(visible)
            name = f"{spec} x{factor:g}"
            print(f"{_row(name, by_band(err).total)}  {agree.a_in_b:>6.2f} of "
                  f"{min(20, agree.count_a):>2}   {agree.b_in_a:>6.2f} of "
                  f"{min(20, agree.count_b):>2}   (visible oracle: {visible.a_in_b:.2f}, "
                  f"{visible.b_in_a:.2f})")
            rows.append({"scene": spec, "rig_factor": factor, "primitives": len(prims),
                         **by_band(err).total.as_dict(),
                         "stereo_in_oracle": agree.a_in_b, "oracle_in_stereo": agree.b_in_a,
                         "stereo_hypotheses": agree.count_a,
                         "oracle_hypotheses": agree.count_b})
    table = by_band(EdgeErrors.concatenate(errors))
    print("\nby distance from the left camera (true point), all scenes:")
    print(f"{'band':<34} {'prims':>5} {'med mm':>8} {'p90 mm':>8} {'med deg':>8} {'<5mm %':>7}")
    for stats in (*table.bands, table.total):
        print(_row(stats.label, stats))
    specs = [r["scene"] for r in rows]
    groups = {"boxes (sharp edges)": lambda s: "box" in s,
              "can, cup, mug (silhouettes)": lambda s: any(o in s for o in ("can", "cup", "mug")),
              "default + clutter": lambda s: not s.startswith("single:")}
    for group, member in groups.items():
        part = by_band(EdgeErrors.concatenate([e for e, sp in zip(errors, specs, strict=True)
                                               if member(sp)]))
        print(f"{group}:")
        for stats in (*part.bands, part.total):
            print(_row(f"  {stats.label}", stats))
    fwd, back = _pooled(agreements, True), _pooled(agreements, False)
    vfwd, vback = _pooled(visible_agreements, True), _pooled(visible_agreements, False)
    print(f"\nhypothesis agreement (pooled top-20 lists): stereo in oracle {fwd:.2f}, "
          f"oracle in stereo {back:.2f}; against the stereo-visible oracle (edges >= 12 deg "
          f"from the rows): {vfwd:.2f}, {vback:.2f}")
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"scenes": rows, "bands": [b.as_dict() for b in (*table.bands, table.total)],
                       "agreement": {"stereo_in_oracle": fwd, "oracle_in_stereo": back,
                                     "stereo_in_visible_oracle": vfwd,
                                     "visible_oracle_in_stereo": vback}},
                      f, indent=1, default=lambda x: None if np.isnan(x) else x)


if __name__ == "__main__":
    main()
