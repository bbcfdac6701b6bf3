"""Run a bench: every round in a fresh process on an executor (:mod:`ega.bench.executors`:
``local``, W ``spawn`` processes at a time, or ``ray``), and merge the summaries.

Each round runs in its own process even when ``workers`` is 1: it shares nothing with another
round (the sampled reach, the filter caches, the simulator; OMPL is seeded before every plan
anyway). A round depends on nothing but its :class:`~ega.bench.protocols.Round`, so a bench gives
the same attempts with any number of workers and on either executor (only the timings differ).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ega.bench.protocols import Round
from ega.outcome import LABELS
from ega.report.tables import wilson  # the report's interval (scipy), one definition

if TYPE_CHECKING:
    from ega.bench.executors import Executor


def run_round(job: Round) -> dict[str, Any]:
    """Run one round (in the calling process) into a fresh memory file; its ``ega.run/1``
    summary with the round's fields added."""
    from ega.behaviour.exploration import Exploration, RunConfig

    memory = Path(job.memory)
    memory.parent.mkdir(parents=True, exist_ok=True)
    for suffix in ("", "-wal", "-shm"):
        Path(str(memory) + suffix).unlink(missing_ok=True)
    config = RunConfig(embodiment=job.embodiment, scene=job.scene, attempts=job.attempts,
                       seed=job.seed, backend=job.backend, ranker=job.ranker,
                       memory=str(memory), grasp_source=job.grasp_source,
                       max_failures=job.max_failures, free_gripper=job.free_gripper,
                       planning_world=job.planning_world, look=job.look)
    summary = Exploration(config).run().to_json()
    summary.update({"round": job.index, "number": job.number, "variant": job.variant,
                    "protocol": job.protocol})
    return summary


def failed_summary(job: Round, error: str) -> dict[str, Any]:
    """The summary of a round that did not run: no attempts, ``error`` (one line) says why."""
    return {"round": job.index, "number": job.number, "variant": job.variant,
            "protocol": job.protocol, "scene": job.scene, "seed": job.seed,
            "memory": job.memory, "error": error.splitlines()[0] if error else "failed",
            "attempts": 0, "outcomes": {k: 0 for k in LABELS}, "objects": 0, "removed": 0,
            "truth": {"lifted": 0}, "seconds": {"total": 0.0}}


def run_round_guarded(job: Round) -> dict[str, Any]:
    """:func:`run_round`, with an exception turned into a failed-round summary (one broken
    round must not lose the others). The round logs as the parent process chose (``ega -v
    bench``), its lines tagged with the round."""
    from ega.logs import follow_parent

    follow_parent(f"round {job.index + 1} {job.scene}")
    try:
        return run_round(job)
    except Exception as exc:
        return failed_summary(job, f"{type(exc).__name__}: {exc}")


def run_rounds(jobs: Sequence[Round], workers: int = 1,
               progress: Callable[[dict[str, Any], int, int], None] | None = None,
               executor: Executor | None = None) -> list[dict[str, Any]]:
    """Run ``jobs``, each in a fresh process, on ``executor`` (default: the local one with
    ``workers`` processes); summaries in job order. ``progress(summary, done, total)`` is
    called as each round finishes."""
    from ega.bench.executors import LocalExecutor

    return (executor or LocalExecutor(workers)).run(jobs, progress)


def metrics(rounds: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Pooled numbers of some rounds.

    ``rounds`` counts the rounds that ran (``errors`` those that failed, with no attempts);
    ``gsr`` = ground-truth successes (an object held after the lift) / attempts;
    ``gsr_sensed`` = sensed *successful* / attempts; ``dr`` = objects removed to the drop zone
    / objects placed; each with its 95 % Wilson interval (``*_ci``: pooled attempts or objects
    taken as independent trials); ``attempts_per_min`` = attempts / summed round wall time × 60
    (one process's throughput).
    """
    from ega.behaviour.coverage import coverage

    attempts = sum(r["attempts"] for r in rounds)
    outcomes = {k: sum(r["outcomes"].get(k, 0) for r in rounds) for k in LABELS}
    lifted = sum(r["truth"]["lifted"] for r in rounds)
    placed = sum(r["objects"] for r in rounds)
    removed = sum(r["removed"] for r in rounds)
    wall = sum(r["seconds"]["total"] for r in rounds)
    failed = sum("error" in r for r in rounds)
    return {"rounds": len(rounds) - failed, "attempts": attempts, "outcomes": outcomes,
            "lifted": lifted, "placed": placed, "removed": removed,
            "gsr": lifted / attempts if attempts else 0.0,
            "gsr_sensed": outcomes["successful"] / attempts if attempts else 0.0,
            "dr": removed / placed if placed else 0.0,
            "gsr_ci": list(wilson(lifted, attempts)),
            "gsr_sensed_ci": list(wilson(outcomes["successful"], attempts)),
            "dr_ci": list(wilson(removed, placed)),
            "collision_rate": outcomes["collision"] / attempts if attempts else 0.0,
            "seconds": wall, "attempts_per_min": 60.0 * attempts / wall if wall else 0.0,
            "errors": failed, "coverage": coverage(rounds)}


ON_EXISTING = ("refuse", "resume", "force")
"""What a bench does with a protocol directory that already holds one: refuse (the default),
resume (keep its finished rounds of the same plan, run the rest) or force (delete it first)."""


def earlier_bench(directory: Path) -> list[Path]:
    """The files of an earlier bench in ``directory``: memories (with their WAL files) and
    ``bench.json``."""
    if not directory.is_dir():
        return []
    return sorted(p for p in directory.rglob("*") if p.is_file()
                  and (p.name == "bench.json" or p.suffix == ".db"
                       or p.name.endswith((".db-wal", ".db-shm"))))


def finished_rounds(directory: Path, jobs: Sequence[Round]) -> dict[int, dict[str, Any]]:
    """Rounds of ``jobs`` (by index) that the earlier ``bench.json`` in ``directory`` records
    as run without error into the same memory (``variant/round-….db``, so a moved bench
    directory resumes too), scene, seed and variant, whose memory file is still there: their
    summaries, to keep."""
    path = directory / "bench.json"
    if not path.is_file():
        return {}
    try:
        earlier = json.loads(path.read_text(encoding="utf-8")).get("rounds", [])
    except (OSError, ValueError):
        return {}
    def key(memory: object) -> tuple[str, ...]:
        return Path(str(memory)).parts[-2:]

    done = {key(r.get("memory")): r for r in earlier if "error" not in r}
    out = {}
    for job in jobs:
        r = done.get(key(job.memory))
        if r is not None and (r.get("scene"), r.get("seed"), r.get("variant")) == (
                job.scene, job.seed, job.variant) and Path(job.memory).is_file():
            out[job.index] = r
    return out


def claim_directory(directory: Path, on_existing: str = "refuse") -> None:
    """Make ``directory`` ready for a bench: an error naming it when it holds an earlier
    bench and ``on_existing`` is ``refuse``; its files deleted with ``force``; kept with
    ``resume``."""
    from ega.errors import EgaError, InputError

    if on_existing not in ON_EXISTING:
        raise EgaError(f"on_existing must be one of {', '.join(ON_EXISTING)}, got "
                       f"{on_existing!r}")
    files = earlier_bench(directory)
    if not files or on_existing == "resume":
        return
    if on_existing == "refuse":
        memories = sum(p.suffix == ".db" for p in files)
        raise InputError(f"{directory}/", "--out", f"holds an earlier bench ({memories} "
                         "memories); pass --resume to keep its finished rounds and run the "
                         "rest, or --force to replace it")
    for p in files:
        p.unlink()


def run_bench(jobs: Sequence[Round], *, workers: int = 1, out: str | Path = "ega-bench",
              progress: Callable[[dict[str, Any], int, int], None] | None = None,
              on_existing: str = "refuse", executor: Executor | None = None) -> dict[str, Any]:
    """Run the rounds on ``executor`` (default: the local one with ``workers`` processes) and
    merge them into the ``ega.bench/1`` document (also written to
    ``<out>/<protocol>/bench.json``). A protocol directory that already holds a bench is
    refused, resumed (its finished rounds of this plan kept, ``resumed`` counts them) or
    replaced, as ``on_existing`` says (:data:`ON_EXISTING`)."""
    from ega.bench.executors import LocalExecutor

    executor = executor or LocalExecutor(workers)
    if not jobs:
        from ega.errors import EgaError

        raise EgaError("the bench has no rounds")
    directory = Path(out) / jobs[0].protocol
    claim_directory(directory, on_existing)
    kept = finished_rounds(directory, jobs) if on_existing == "resume" else {}
    t0 = time.perf_counter()
    fresh = executor.run([j for j in jobs if j.index not in kept], progress) \
        if len(kept) < len(jobs) else []
    rounds = sorted([*kept.values(), *fresh], key=lambda s: s["round"])
    doc = bench_document(jobs, rounds, executor=executor, wall=time.perf_counter() - t0,
                         resumed=len(kept))
    write_document(doc, Path(out) / jobs[0].protocol / "bench.json")
    return doc


def bench_document(jobs: Sequence[Round], rounds: Sequence[dict[str, Any]], *,
                   executor: Executor, wall: float, resumed: int) -> dict[str, Any]:
    """The ``ega.bench/1`` document of one bench: its planned ``jobs`` (one protocol,
    embodiment and backend) and their summaries ``rounds`` in round order; ``wall`` [s] the
    time the rounds took, ``resumed`` how many were kept from an earlier run."""
    variants = list(dict.fromkeys(j.variant for j in jobs))
    first = jobs[0]
    return {
        "format": "ega.bench/1", "protocol": first.protocol, "embodiment": first.embodiment,
        "backend": first.backend, "free_gripper": first.free_gripper, "look": first.look,
        "executor": executor.name, "workers": executor.workers,
        "wall": wall, "resumed": resumed,
        "variants": {v: metrics([r for r in rounds if r["variant"] == v]) for v in variants},
        "rounds": list(rounds),
    }


def write_document(doc: dict[str, Any], path: Path) -> Path:
    """Write ``doc`` as indented JSON to ``path`` (its directory made) and name the file in
    ``doc["file"]`` (after writing: the file does not name itself)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    doc["file"] = str(path)
    return path
