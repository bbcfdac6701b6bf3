"""Benchmark the simulated world: build + settle of 10 objects, and one stereo render.

Targets: build + settle of ``clutter:10`` < 2 s; a 640 × 480 stereo pair (left, right, depth,
segmentation) < 150 ms. Ratios are against a bare floor-only world measured in the same process.

    python benchmarks/bench_world.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from ega.sim import Scene, build_world, load_scene  # noqa: E402


def _time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    load_scene("clutter:10")  # warm the imports (scipy, trimesh) outside the timings

    bare = Scene("floor-only")
    t_bare_build = _time(lambda: build_world(bare), args.repeat)
    t_load = _time(lambda: load_scene("clutter:10"), args.repeat)
    t_build = _time(lambda: build_world(load_scene("clutter:10")), args.repeat)
    world = build_world(load_scene("clutter:10"))
    report = world.settle_report
    bare_world = build_world(bare)

    t0 = time.perf_counter()
    world.render_stereo()
    t_first = time.perf_counter() - t0
    t_render = _time(world.render_stereo, 3 * args.repeat)
    bare_world.render_stereo()
    t_bare_render = _time(bare_world.render_stereo, 3 * args.repeat)

    rows = [
        ("floor-only build + settle", t_bare_build, 1.0, None),
        ("clutter:10 scene load (placement)", t_load, t_load / t_bare_build, None),
        ("clutter:10 load + build + settle", t_build, t_build / t_bare_build, 2.0),
        ("  of which settling (wall)", report.wall_time, report.wall_time / t_bare_build, None),
        ("first render (creates the renderer)", t_first, t_first / t_bare_render, None),
        ("floor-only stereo render", t_bare_render, 1.0, None),
        ("clutter:10 stereo render", t_render, t_render / t_bare_render, 0.150),
    ]
    print(f"settled clutter:10 in {report.sim_time:.2f} s simulated, {report.steps} steps, "
          f"ok={report.ok}, {world.data.ncon} contacts")
    print(f"{'stage':<38} {'time [ms]':>10} {'x baseline':>11} {'target':>8}")
    for name, t, ratio, target in rows:
        mark = "" if target is None else (f"{1000 * target:.0f} ms" +
                                          (" ok" if t < target else " MISSED"))
        print(f"{name:<38} {1000 * t:>10.1f} {ratio:>11.2f} {mark:>8}")
    world.close()
    bare_world.close()


if __name__ == "__main__":
    main()
