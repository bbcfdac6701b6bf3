"""Benchmark: hypotheses for 2,000 primitives in 200 contours (target: < 0.3 s of compute).

Prints the median time of the vectorised stage and its ratio against the plain-loop reference
of the contour relations, run in the same process on a smaller scene (both sizes printed).

    python benchmarks/bench_hypotheses.py [--repeats 7] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from geometry.reference import reference_similar_pairs  # noqa: E402

from ega.geometry.contours import contour_relations  # noqa: E402
from ega.geometry.hypotheses import generate  # noqa: E402
from ega.geometry.params import RelationParams  # noqa: E402
from ega.geometry.synthetic import random_boxes  # noqa: E402


def median_seconds(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true", help="smaller reference scene (CI)")
    args = parser.parse_args()

    big = random_boxes(50, primitives_per_edge=10, seed=0)
    generate(big)  # warm-up: first-call allocations and imports
    t_big = median_seconds(lambda: generate(big), args.repeats)
    counts = generate(big).counts
    print(f"hypotheses, {counts['primitives']} primitives / {counts['contours']} contours: "
          f"median {t_big * 1e3:.1f} ms over {args.repeats} runs "
          f"({counts['similar_pairs']} similar pairs, {counts['hypotheses']} hypotheses) "
          f"target < 300 ms: {'ok' if t_big < 0.3 else 'MISSED'}")

    small = random_boxes(4 if args.quick else 10, primitives_per_edge=10, seed=1)
    params = RelationParams()
    t_vec = median_seconds(lambda: contour_relations(small, params), args.repeats)
    t_ref = median_seconds(lambda: reference_similar_pairs(small, params), 1)
    print(f"contour relations, {len(small)} primitives / {small.contour_count} contours: "
          f"vectorised {t_vec * 1e3:.2f} ms, loop reference {t_ref * 1e3:.1f} ms, "
          f"ratio {t_ref / t_vec:.0f}x")


if __name__ == "__main__":
    main()
