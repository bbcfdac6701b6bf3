"""Benchmark: time of the ``stereo`` backend from an image pair to primitives and contours, on ONE
core, at 640 × 480 and 1024 × 768.

The process pins itself to one CPU (``os.sched_setaffinity``) and limits every thread pool to
one thread before numpy, scipy and OpenCV start (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``,
``MKL_NUM_THREADS`` = 1, ``cv2.setNumThreads(1)``, ``scipy.fft`` workers 1). The pairs are the
simulator's ``default`` scene rendered by the usual rig (640 × 480, f = 540 px) and by the same
rig at 1024 × 768 with the focal length scaled (f = 864 px: the same field of view). Each size
runs ``--repeats`` times after one warm-up run (precomputed filters are then cached, as in a
running system); reported are the median per stage and of the total, the 100 ms target at
640 × 480 (issue #13), and ratios against baselines measured in the same process: 1024 × 768 against
640 × 480 (compare with the pixel ratio 2.56), and the total against the filter stage alone.

    python benchmarks/perception.py [--repeats 9] [--json FILE] [--all-cores]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

TARGET = 0.100
"""Target median time of a 640 × 480 pair on one core [s] (issue #13: the edges, ≤ 100 ms)."""
SIZES = ((640, 480), (1024, 768))


def limit_to_one_core() -> int | None:
    """Pin the process to its first allowed CPU and cap the thread pools; the CPU, or None where
    affinity cannot be set. Must run before numpy / OpenCV are imported."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMEXPR_NUM_THREADS"):
        os.environ[var] = "1"
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return cpu


def capture_at(width: int, height: int):  # noqa: ANN201 (ega.specs.Capture; sim imported late)
    """The default scene's capture through the rig at ``width`` × ``height`` [px], focal length
    scaled with the width (540 px at 640)."""
    from dataclasses import replace

    from ega.sim import build_world, load_scene
    from ega.specs import Capture

    scene = load_scene("default")
    scene = replace(scene, rig=replace(scene.rig, width=width, height=height,
                                       focal=540.0 * width / 640.0))
    world = build_world(scene)
    cap = world.capture()
    world.close()
    return Capture(cap.left, cap.right, cap.calibration)


def time_pipeline(capture, repeats: int,  # noqa: ANN001 (ega.specs.Capture)
                  options: dict[str, str] | None = None
                  ) -> tuple[dict[str, float], float, float, int, int]:
    """Median wall-clock seconds per stage and of the total over ``repeats`` runs (after a
    warm-up), the median CPU seconds of the process per run (less sensitive to other load on a
    shared machine), and the primitive and contour counts."""
    from ega.vision_backends.stereo.pipeline import StereoBackend

    backend = StereoBackend().with_options(options or {})
    result = backend.run(capture)
    runs, cpu = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        runs.append(backend.run(capture).seconds)
        cpu.append(time.process_time() - c0)
    stages = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    total = statistics.median(sum(r.values()) for r in runs)
    return (stages, total, statistics.median(cpu), len(result.primitives),
            result.primitives.contour_count)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9, help="timed runs per size (≥ 7)")
    parser.add_argument("--json", help="also write the numbers to this JSON file")
    parser.add_argument("--all-cores", action="store_true",
                        help="do not pin to one core (for comparison)")
    parser.add_argument("-o", "--option", action="append", default=[],
                        help="stereo option SECTION.FIELD=VALUE (repeatable), e.g. "
                             "filter.channels=luminance or dense.enabled=false")
    args = parser.parse_args()
    options = dict(item.split("=", 1) for item in args.option)
    cpu = None if args.all_cores else limit_to_one_core()
    os.environ.setdefault("MUJOCO_GL", "egl")
    import cv2
    import scipy.fft

    if not args.all_cores:
        cv2.setNumThreads(1)
    repeats = max(7, args.repeats)
    report: dict[str, object] = {"cpu": cpu, "repeats": repeats, "sizes": {}}
    where = "all cores" if args.all_cores else f"one core (CPU {cpu})"
    print(f"stereo pipeline, default scene, median of {repeats} runs on {where} [ms]"
          + (f", options {' '.join(args.option)}" if args.option else ""))
    totals = {}
    with scipy.fft.set_workers(os.cpu_count() or 1 if args.all_cores else 1):
        for width, height in SIZES:
            stages, total, cpu_s, n_prims, n_contours = time_pipeline(
                capture_at(width, height), repeats, options)
            totals[(width, height)] = total
            print(f"{width}x{height}: " + ", ".join(f"{k} {v * 1e3:.1f}"
                                                   for k, v in stages.items())
                  + f"; total {total * 1e3:.1f} ms (CPU {cpu_s * 1e3:.1f} ms; {n_prims} "
                    f"primitives, {n_contours} contours); total / filter "
                    f"{total / stages['filter']:.2f}")
            report["sizes"][f"{width}x{height}"] = {  # type: ignore[index]
                "stages_ms": {k: v * 1e3 for k, v in stages.items()}, "total_ms": total * 1e3,
                "cpu_ms": cpu_s * 1e3, "primitives": n_prims, "contours": n_contours}
    small, large = totals[SIZES[0]], totals[SIZES[1]]
    ratio = large / small
    pixels = SIZES[1][0] * SIZES[1][1] / (SIZES[0][0] * SIZES[0][1])
    ok = small <= TARGET
    cpu_small = report["sizes"]["640x480"]["cpu_ms"]  # type: ignore[index]
    print(f"640x480 total {small * 1e3:.1f} ms: {'meets' if ok else 'MISSES'} the "
          f"{TARGET * 1e3:.0f} ms target ({small / TARGET:.2f} of it; CPU time "
          f"{cpu_small:.1f} ms — on a loaded machine the wall time includes waiting for the core)")
    print(f"1024x768 / 640x480 = {ratio:.2f} (pixel ratio {pixels:.2f})")
    report.update({"target_ms": TARGET * 1e3, "meets_target": ok, "ratio_1024_to_640": ratio})
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=1)
    sys.exit(0)


if __name__ == "__main__":
    main()
