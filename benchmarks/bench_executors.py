"""Benchmark: rounds/min of one fixed bench plan on each executor and worker count.

Runs the same plan (default: ``packed``, 4 rounds of 3 attempts, oracle backend) with
``--executor local`` and ``--executor ray`` (a local Ray instance, when the ray extra is
installed) at 1 and 2 workers, in this order and then reversed; prints rounds/min, attempts/min,
the mean round time, the parallel efficiency (round seconds summed / (wall x workers)) and the
ratio against local with one worker from the same process; checks that every setting gave the
same per-round results. Then what bounds N machines: the memory bytes a round ships and the
driver's time to merge one round (``ega memory merge`` into a fresh file).

    python benchmarks/bench_executors.py [--protocol packed] [--rounds 4] [--attempts 3]
                                         [--workers 1,2] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from ega.behaviour.merge import merge_memories
from ega.bench import plan_rounds, run_bench
from ega.bench.executors import make_executor


def per_round(doc: dict) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in ("seconds", "memory")} for r in doc["rounds"]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--protocol", default="packed")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--attempts", type=int, default=3)
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--repeats", type=int, default=2, help="passes (the second reversed)")
    parser.add_argument("--quick", action="store_true",
                        help="single box_small, 2 rounds of 1 attempt, one pass (CI)")
    args = parser.parse_args()
    plan = dict(rounds=args.rounds, attempts=args.attempts)
    protocol = args.protocol
    if args.quick:
        protocol, plan, args.repeats = "single", dict(objects=["box_small"], rounds=2,
                                                      attempts=1), 1
    try:
        import ray  # noqa: F401
        names = ["local", "ray"]
    except ImportError:
        names = ["local"]
    settings = [(n, int(w)) for n in names for w in args.workers.split(",")]
    order = [s for k in range(args.repeats) for s in (settings if k % 2 == 0 else settings[::-1])]
    walls: dict[tuple[str, int], list[float]] = {s: [] for s in settings}
    round_seconds: dict[tuple[str, int], list[float]] = {s: [] for s in settings}
    attempts = 0
    reference: list[dict] | None = None
    with tempfile.TemporaryDirectory() as tmp:
        for k, (name, workers) in enumerate(order):
            out = Path(tmp) / f"{k}-{name}-{workers}"
            jobs = plan_rounds(protocol, embodiment="rx60_parallel", out=out, backend="oracle",
                               **plan)
            t0 = time.perf_counter()
            with make_executor(name, workers) as executor:
                doc = run_bench(jobs, out=out, executor=executor)
            walls[(name, workers)].append(time.perf_counter() - t0)
            round_seconds[(name, workers)].append(sum(r["seconds"]["total"] for r in doc["rounds"]))
            attempts = sum(r["attempts"] for r in doc["rounds"])
            if reference is None:
                reference = per_round(doc)
            assert per_round(doc) == reference, f"{name} x{workers} gave other rounds"
            memories = sorted(out.rglob("round-*.db"))
        sizes = [p.stat().st_size for p in memories]
        merge_times = []
        for p in memories:
            t0 = time.perf_counter()
            merge_memories(Path(tmp) / f"merged-{p.stem}.db", [p])
            merge_times.append(time.perf_counter() - t0)
    rounds = len(reference or [])
    print(f"plan: {protocol} {plan}, oracle, rx60_parallel: {rounds} rounds, {attempts} "
          f"attempts; {args.repeats} pass(es); the same per-round results on every setting")
    print(f"{'executor':<10}{'workers':>8}{'wall s':>9}{'rounds/min':>12}{'att/min':>9}"
          f"{'round s':>9}{'efficiency':>12}{'ratio':>7}")
    base = rounds / statistics.median(walls[("local", 1)]) * 60 if ("local", 1) in walls else None
    for name, workers in settings:
        wall = statistics.median(walls[(name, workers)])
        rate = rounds / wall * 60
        busy = statistics.median(round_seconds[(name, workers)])
        ratio = f"{rate / base:7.2f}" if base else f"{'':>7}"
        print(f"{name:<10}{workers:>8}{wall:>9.1f}{rate:>12.1f}{attempts / wall * 60:>9.1f}"
              f"{busy / rounds:>9.1f}{busy / (wall * workers):>12.2f}{ratio}")
    print(f"a round's memory: median {statistics.median(sizes) / 1e6:.2f} MB "
          f"(max {max(sizes) / 1e6:.2f}); the driver merges one in median "
          f"{statistics.median(merge_times) * 1000:.0f} ms")


if __name__ == "__main__":
    main()
