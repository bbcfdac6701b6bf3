"""The ``learning`` protocol: close the loop of paper §7 — gather, learn, compare on new scenes.

1. **Gather** (training scenes): ``rounds`` rounds; round r runs scene ``TRAINING_KINDS[r mod 3]``
   (``packed:K``, ``pile:K``, ``clutter:5``) with seed K = 1000·s + r. Every fourth round
   (r mod 4 = 3) ranks with ``random`` instead of ``verticality``, so the memory holds failures
   *and* successes of grasps the heuristic would not have chosen first.
2. **Learn**: the RBF network (:func:`ega.learning.evaluation.train_on_all`) on every evaluated
   training attempt, unstable ones left out, saved to ``<out>/learning/model.npz``; plus the
   paper's evaluation (:func:`ega.learning.evaluation.evaluate`: 20 random splits, the top
   10 test grasps vs 10 random ones; top = half the test set when that is smaller than 10, see
   :data:`MIN_TOP`) when there are enough attempts. Too few trainable attempts (fewer
   than :data:`MIN_TRAINABLE`) or a single outcome class skip the learned leg, with the reason.
3. **Compare** (held-out scenes): ``held_out`` rounds per ranker, the same three kinds with seeds
   K = 1000·s + 500 + r (never used for training), ranked by ``verticality`` and by
   ``learned:<model>`` (and ``learned:<model>,ucb=B`` with ``ucb``), each on the same scenes.

Every round runs in a fresh process (:func:`ega.bench.runner.run_rounds`, on either executor)
with no stop rule but the budget (``max_failures`` = 0), so a bench is deterministic for a seed,
any ``workers`` and either executor.
The held-out verticality rounds run together with the training rounds (they do not depend on
the model); the learned rounds after training.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from ega.bench.protocols import Round, round_seed
from ega.bench.runner import metrics, run_rounds
from ega.errors import EgaError

if TYPE_CHECKING:
    from ega.bench.executors import Executor

PROTOCOL = "learning"
TRAINING_KINDS = ("packed", "pile", "clutter:5")
"""Scene kinds, cycled over the rounds (training and held-out alike)."""
RANDOM_EVERY = 4
"""Training round r ranks with ``random`` when r mod RANDOM_EVERY = RANDOM_EVERY − 1."""
HELD_OUT_OFFSET = 500
"""Held-out round r has seed 1000·s + HELD_OUT_OFFSET + r (training rounds: 1000·s + r)."""
DEFAULT_ROUNDS = 12
DEFAULT_ATTEMPTS = 6
MIN_TRAINABLE = 10
"""Fewer trainable (evaluated, not unstable) attempts than this: no model is learned."""
EVAL_REPEATS, EVAL_TOP, EVAL_TEST_FRACTION = 20, 10, 0.15
"""The paper's evaluation: 20 random splits, top 10 of a test set of about 15 % (20 of 137)."""
MIN_TOP = 3
"""The evaluation picks top = min(10, test set // 2) grasps (the paper's 10 of 20: with top =
the whole test set, learned and random pick the same grasps); below MIN_TOP it is skipped."""


@dataclass(frozen=True)
class LearningRound(Round):
    """A :class:`Round` whose ranker is given directly (``learned:MODEL.npz`` is not a variant).

    Attributes:
        ranker_value: the ranker's CLI value, e.g. ``verticality`` or ``learned:m.npz,ucb=0.3``.
        phase: ``train`` or ``held-out``.
    """

    ranker_value: str = "verticality"
    phase: str = "train"
    KIND: ClassVar[str] = "learning"

    @property
    def grasp_source(self) -> str:
        """Always the paper's EGAs."""
        return "ega"

    @property
    def ranker(self) -> str:
        """The round's ranker value."""
        return self.ranker_value

    @property
    def planning_world(self) -> str:
        """The default planning world (``ega run``'s)."""
        from ega.behaviour.exploration import RunConfig

        return RunConfig.planning_world


def scene_of(number: int, seed: int) -> str:
    """The scene of round ``number`` seeded ``seed`` (``pile:K``/``packed:K`` carry the seed)."""
    kind = TRAINING_KINDS[number % len(TRAINING_KINDS)]
    return kind if ":" in kind else f"{kind}:{seed}"


def _round(index: int, variant: str, number: int, seed: int, ranker: str, phase: str,
           attempts: int, embodiment: str, backend: str, out: Path) -> LearningRound:
    scene = scene_of(number, seed)
    name = scene.replace(":", "-")
    memory = out / PROTOCOL / variant / f"round-{number:03d}-{name}-s{seed}.db"
    return LearningRound(index=index, protocol=PROTOCOL, variant=variant, number=number,
                         scene=scene, seed=seed, attempts=attempts, max_failures=0,
                         embodiment=embodiment, backend=backend, memory=str(memory),
                         ranker_value=ranker, phase=phase)


def plan_training(*, embodiment: str, rounds: int, attempts: int, seed: int, backend: str,
                  out: Path) -> list[LearningRound]:
    """The gathering rounds (see the module docstring)."""
    return [_round(r, "train", r, round_seed(seed, r),
                   "random" if r % RANDOM_EVERY == RANDOM_EVERY - 1 else "verticality", "train",
                   attempts, embodiment, backend, out) for r in range(rounds)]


def plan_held_out(variant: str, ranker: str, *, first_index: int, rounds: int, attempts: int,
                  seed: int, embodiment: str, backend: str, out: Path) -> list[LearningRound]:
    """``rounds`` held-out rounds of one ranker; every ranker meets the same scenes."""
    return [_round(first_index + r, variant, r, round_seed(seed, HELD_OUT_OFFSET + r), ranker,
                   "held-out", attempts, embodiment, backend, out) for r in range(rounds)]


def learn(memories: Sequence[str | Path], model: str | Path, seed: int = 0) -> dict[str, Any]:
    """Train on the attempts of ``memories`` and save the model; never raises for too little data.

    Returns ``{"evaluated", "trainable", "successful", "unstable", "model", "units",
    "evaluation", "skipped"}``: ``model`` is None and ``skipped`` the reason when no model could
    be learned; ``evaluation`` is :func:`~ega.learning.evaluation.evaluate`'s result or
    ``{"skipped": reason}``.
    """
    from ega.behaviour.memory import EpisodicMemory
    from ega.learning.evaluation import Dataset, NotEnoughData, evaluate, train_on_all

    rows: list[dict[str, Any]] = []
    for path in memories:
        if Path(path).is_file():
            with EpisodicMemory(path, read_only=True) as memory:
                rows.extend(memory.attempts())
    data = Dataset.from_attempts(rows)
    trainable = data.label != "unstable"
    successes = int(data.success[trainable].sum())
    out: dict[str, Any] = {"evaluated": len(data), "trainable": int(trainable.sum()),
                           "successful": successes,
                           "unstable": int((data.label == "unstable").sum()),
                           "model": None, "units": 0, "skipped": None}
    test_size = int(round(EVAL_TEST_FRACTION * len(data)))
    top = min(EVAL_TOP, test_size // 2)
    if top < MIN_TOP:
        need = int(math.ceil(2 * MIN_TOP / EVAL_TEST_FRACTION))
        out["evaluation"] = {"skipped": f"{len(data)} evaluated attempts give a test set of "
                                        f"{test_size}; top-vs-random needs at least "
                                        f"{2 * MIN_TOP} test grasps ({need} attempts)"}
    else:
        try:
            out["evaluation"] = evaluate(data, EVAL_REPEATS, top, EVAL_TEST_FRACTION, seed)
        except NotEnoughData as exc:
            out["evaluation"] = {"skipped": str(exc)}
    if out["trainable"] < MIN_TRAINABLE:
        out["skipped"] = (f"only {out['trainable']} trainable attempts (need {MIN_TRAINABLE}); "
                          "run more or longer training rounds (--rounds, --attempts)")
    elif successes in (0, out["trainable"]):
        only = "successful" if successes else "failures"
        out["skipped"] = (f"all {out['trainable']} trainable attempts are {only}; learning "
                          "needs both outcomes")
    if out["skipped"]:
        return out
    net = train_on_all(data, seed=seed, metadata={"protocol": PROTOCOL, "seed": seed,
                                                  "memories": len(memories)})
    Path(model).parent.mkdir(parents=True, exist_ok=True)
    net.save(model)
    out.update(model=str(model), units=int(net.metadata["units"]))
    return out


Progress = Callable[[dict[str, Any], int, int], None]


def run_learning(*, embodiment: str, rounds: int | None = None, attempts: int | None = None,
                 seed: int = 0, workers: int = 1, backend: str = "oracle",
                 out: str | Path = "ega-bench", ucb: float | None = None,
                 held_out: int | None = None, progress: Progress | None = None,
                 executor: Executor | None = None) -> dict[str, Any]:
    """Run the protocol on ``executor`` (default: the local one with ``workers`` processes);
    the ``ega.bench/1`` document with a ``learning`` section (also written to
    ``<out>/learning/bench.json``). ``held_out`` defaults to max(1, rounds // 2)."""
    from ega.bench.executors import LocalExecutor

    executor = executor or LocalExecutor(workers)
    rounds = DEFAULT_ROUNDS if rounds is None else rounds
    attempts = DEFAULT_ATTEMPTS if attempts is None else attempts
    held_out = max(1, rounds // 2) if held_out is None else held_out
    if rounds < 1 or attempts < 1 or held_out < 1:
        raise EgaError(f"the learning bench needs at least one round and one attempt, got "
                       f"rounds={rounds}, attempts={attempts}, held_out={held_out}")
    if max(rounds, held_out) > HELD_OUT_OFFSET:
        raise EgaError(f"at most {HELD_OUT_OFFSET} rounds (training and held-out seeds would "
                       "overlap)")
    out = Path(out)
    model = out / PROTOCOL / "model.npz"
    if "," in str(model):
        raise EgaError(f"--out must not contain ',' (the model path {model} goes into a ranker "
                       "value)")
    common: dict[str, Any] = {"attempts": attempts, "seed": seed, "embodiment": embodiment,
                              "backend": backend, "out": out}
    t0 = time.perf_counter()
    train_jobs = plan_training(rounds=rounds, **common)
    base = plan_held_out("verticality", "verticality", first_index=rounds, rounds=held_out,
                         **common)
    first = run_rounds([*train_jobs, *base], progress=progress, executor=executor)
    trained = learn([j.memory for j in train_jobs], model, seed)
    learned: list[LearningRound] = []
    if trained["model"] is not None:
        rankers = {"learned": f"learned:{model}"}
        if ucb is not None:
            rankers["learned+ucb"] = f"learned:{model},ucb={ucb:g}"
        for k, (variant, value) in enumerate(rankers.items()):
            learned += plan_held_out(variant, value, first_index=rounds + (k + 1) * held_out,
                                     rounds=held_out, **common)
    second = run_rounds(learned, progress=progress, executor=executor) if learned else []
    summaries = sorted([*first, *second], key=lambda s: s["round"])
    jobs: list[LearningRound] = [*train_jobs, *base, *learned]
    return _document(jobs, summaries, trained, executor, time.perf_counter() - t0, ucb, out)


def _document(jobs: list[LearningRound], summaries: list[dict[str, Any]],
              trained: dict[str, Any], executor: Executor, wall: float, ucb: float | None,
              out: Path) -> dict[str, Any]:
    by_variant: dict[str, list[dict[str, Any]]] = {}
    for job, summary in zip(jobs, summaries, strict=True):
        summary.update(phase=job.phase, ranker=job.ranker)
        by_variant.setdefault(job.variant, []).append(summary)
    training = by_variant.pop("train")
    held = {v: metrics(rs) for v, rs in by_variant.items()}
    per_ranker: dict[str, Any] = {v: {"ranker": rs[0]["ranker"], **held[v]}
                                  for v, rs in by_variant.items()}
    if trained["model"] is None:
        per_ranker["learned"] = {"skipped": trained["skipped"]}
    train_m = metrics(training)
    section = {
        "training": {**train_m, "scenes": [[r["scene"], r["seed"]] for r in training],
                     "rankers": {k: sum(r["ranker"] == k for r in training)
                                 for k in ("verticality", "random")},
                     **{k: trained[k] for k in ("evaluated", "trainable", "successful",
                                                "unstable")}},
        "model": trained["model"], "units": trained["units"], "skipped": trained["skipped"],
        "evaluation": trained["evaluation"], "ucb": ucb,
        "held_out": {"scenes": [[r["scene"], r["seed"]] for r in by_variant["verticality"]],
                     "rankers": per_ranker},
    }
    first = jobs[0]
    doc = {"format": "ega.bench/1", "protocol": PROTOCOL, "embodiment": first.embodiment,
           "backend": first.backend, "executor": executor.name, "workers": executor.workers,
           "wall": wall, "variants": held,
           "learning": section, "rounds": summaries}
    path = out / PROTOCOL / "bench.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    doc["file"] = str(path)
    return doc


__all__ = ["HELD_OUT_OFFSET", "LearningRound", "MIN_TRAINABLE", "PROTOCOL", "learn",
           "plan_held_out", "plan_training", "run_learning", "scene_of"]
