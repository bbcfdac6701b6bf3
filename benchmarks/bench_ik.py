"""IK benchmark: damped least squares with random or sampled restarts (:mod:`ega.robot.reach`) vs.
the same solver without restarts.

Targets are FK poses of uniform random in-limit configurations (all reachable); every solve
starts from the embodiment's home configuration. Prints success rate and time per solve of
each variant and their ratios, run in the same process.

    python benchmarks/bench_ik.py [--embodiment rx60_parallel] [--n 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ega.plugins.manager import get_plugin_manager
from ega.robot.ik import IKOptions
from ega.robot.reach import reach_samples


def run(kin, targets, seed, options: IKOptions, restarts: str = "random") -> dict[str, float]:
    """Solve every target; success rate and time statistics [ms]."""
    times, ok, attempts, iterations = [], [], [], []
    for T in targets:
        t0 = time.perf_counter()
        r = kin.ik(T, seed=seed, options=options, restarts=restarts)
        times.append(time.perf_counter() - t0)
        ok.append(r.success)
        attempts.append(r.attempts)
        iterations.append(r.iterations)
    t = np.array(times) * 1e3
    return {"success": float(np.mean(ok)), "mean_ms": float(t.mean()),
            "median_ms": float(np.median(t)), "p95_ms": float(np.percentile(t, 95)),
            "max_ms": float(t.max()), "attempts": float(np.mean(attempts)),
            "iterations": float(np.mean(iterations))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--embodiment", default="rx60_parallel")
    ap.add_argument("--n", type=int, default=1000, help="number of targets")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    robot = get_plugin_manager().embodiments.get(args.embodiment).factory()
    kin = robot.kinematics
    rng = np.random.default_rng(args.seed)
    qs = kin.random_configuration(rng, args.n)
    targets = [kin.fk(q) for q in qs]
    t0 = time.perf_counter()
    for q in qs:
        kin.fk(q)
    fk_us = (time.perf_counter() - t0) / args.n * 1e6

    default = IKOptions()
    filters = IKOptions(max_attempts=4)
    variants = {
        "DLS + restarts (default)": (default, "random"),
        "DLS, no restarts": (IKOptions(max_attempts=1), "random"),
        "DLS, no restarts, 200 steps, no stall exit": (IKOptions(
            max_attempts=1, max_iterations=200, stall_iterations=10**6), "random"),
        "DLS + 3 random restarts": (filters, "random"),
        "DLS + 3 sampled restarts (the filters')": (filters, "sampled"),
    }
    reach_samples(kin)  # made once per arm and process: not part of a solve

    print(f"{args.embodiment}: {args.n} reachable targets (FK of random in-limit q), seed = home,"
          f" tolerance {default.position_tolerance * 1e3:g} mm / "
          f"{np.degrees(default.orientation_tolerance):.3g}°;  FK {fk_us:.1f} µs")
    print(f"{'variant':45s} {'success':>8s} {'mean':>8s} {'median':>8s} {'p95':>8s} {'max':>8s}"
          f" {'attempts':>9s} {'steps':>7s}")
    results = {}
    for name, (opts, restarts) in variants.items():
        r = results[name] = run(kin, targets, robot.home, opts, restarts)
        print(f"{name:45s} {r['success'] * 100:7.1f}% {r['mean_ms']:6.3f}ms {r['median_ms']:6.3f}ms"
              f" {r['p95_ms']:6.3f}ms {r['max_ms']:6.2f}ms {r['attempts']:9.2f} "
              f"{r['iterations']:7.1f}")
    base = results["DLS, no restarts"]
    main_r = results["DLS + restarts (default)"]
    print(f"ratio restarts / no restarts: success ×{main_r['success'] / base['success']:.3f}, "
          f"mean time ×{main_r['mean_ms'] / base['mean_ms']:.2f}")

    far = np.eye(4)
    far[:3, 3] = robot.base_pose[:3, 3] + [2.0, 0.0, 0.5]
    r = run(kin, [far] * 20, robot.home, default)
    print(f"unreachable target (all {default.max_attempts} attempts fail): "
          f"{r['mean_ms']:.2f} ms per solve")
    r = run(kin, [far] * 20, robot.home, filters, "sampled")
    print(f"the same, sampled restarts (no sample near it: the seed only): "
          f"{r['mean_ms']:.2f} ms per solve")


if __name__ == "__main__":
    main()
