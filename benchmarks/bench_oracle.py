"""Benchmark the ``oracle`` vision backend on ``single:box_large``, ``default`` and ``clutter:10``.

Target: ``clutter:10`` perceives in < 0.3 s. Ratios are against the single box, measured in
the same process.

    python benchmarks/bench_oracle.py [--repeat 10]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from ega.sim import build_world, load_scene  # noqa: E402
from ega.timing import StageTimer  # noqa: E402
from ega.vision_backends.oracle import NoiseParams, OracleParams, make_backend  # noqa: E402

SCENES = ("single:box_large", "default", "clutter:10")
TARGET = 0.3  # [s] for clutter:10


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10)
    args = ap.parse_args()
    backends = {"exact": make_backend(),
                "depth test": make_backend(OracleParams(visibility="depth")),
                "noise on": make_backend(OracleParams(noise=NoiseParams()))}
    rows = []
    baseline = None
    for scene in SCENES:
        world = build_world(load_scene(scene))
        capture = world.capture()
        for label, backend in backends.items():
            backend.perceive(capture)  # warm caches (mesh topology, numpy)
            times, stages = [], StageTimer()
            for _ in range(args.repeat):
                timer = StageTimer()
                t0 = time.perf_counter()
                prims = backend.perceive(capture, timer=timer)
                times.append(time.perf_counter() - t0)
                for k, v in timer.seconds.items():
                    stages.seconds[k] = stages.seconds.get(k, 0.0) + v / args.repeat
            t = statistics.median(times)
            baseline = baseline or t
            rows.append((scene, label, len(prims), prims.contour_count, t, t / baseline, stages))
        world.close()
    print(f"{'scene':<18} {'backend':<11} {'prims':>6} {'conts':>6} {'time [ms]':>10} "
          f"{'x box':>7}  stages [ms]")
    for scene, label, n, c, t, ratio, stages in rows:
        detail = " ".join(f"{k} {1000 * v:.1f}" for k, v in stages.seconds.items())
        mark = ""
        if scene == "clutter:10" and label == "exact":
            mark = f"  (target {1000 * TARGET:.0f} ms: {'ok' if t < TARGET else 'MISSED'})"
        print(f"{scene:<18} {label:<11} {n:>6} {c:>6} {1000 * t:>10.1f} {ratio:>7.1f}  "
              f"{detail}{mark}")


if __name__ == "__main__":
    main()
