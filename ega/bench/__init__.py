"""Benchmarks of the grasping behaviour: the paper's protocols and VGN's clutter removal, with
baselines in the same harness (``ega bench``; docs/bench.md).

- :func:`plan_rounds` — the rounds of a protocol (:mod:`ega.bench.protocols`), each a plain-data
  :class:`Round` (:meth:`Round.to_spec`, :func:`round_from_spec`);
- :func:`run_bench` — run them on an executor and merge (:mod:`ega.bench.runner`);
- :func:`make_executor` — ``local`` (fresh processes here) or ``ray`` (a Ray task per round)
  (:mod:`ega.bench.executors`).
"""

from ega.bench.executors import EXECUTORS, Executor, LocalExecutor, RayExecutor, make_executor
from ega.bench.protocols import PROTOCOLS, VARIANTS, Round, plan_rounds, round_from_spec, round_seed
from ega.bench.runner import metrics, run_bench, run_round, run_rounds

__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "PROTOCOLS", "RayExecutor", "VARIANTS",
           "Round", "make_executor", "metrics", "plan_rounds", "round_from_spec", "round_seed",
           "run_bench", "run_round", "run_rounds"]
