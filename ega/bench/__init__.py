"""Benchmarks of the grasping behaviour: the paper's protocols and VGN's clutter removal, with
baselines in the same harness (``ega bench``; docs/bench.md).

- :func:`plan_rounds` — the rounds of a protocol (:mod:`ega.bench.protocols`);
- :func:`run_bench` — run them in fresh processes and merge (:mod:`ega.bench.runner`).
"""

from ega.bench.protocols import PROTOCOLS, VARIANTS, Round, plan_rounds, round_seed
from ega.bench.runner import metrics, run_bench, run_round, run_rounds

__all__ = ["PROTOCOLS", "VARIANTS", "Round", "metrics", "plan_rounds", "round_seed",
           "run_bench", "run_round", "run_rounds"]
