"""Rounds that survive a crash: each finished round leaves its summary beside its memory.

A round is *done* when its memory file and ``<memory>.summary.json`` (its ``ega.run/1``
summary, written atomically by the driver once the round has landed) both exist. Running a
list of rounds again skips the done ones and reruns the others from scratch (a memory left by
an interrupted round is deleted first, so no round is counted twice or appends to a half run).
A failed round (its summary has ``error``) is not done: it runs again.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ega.bench.executors import Executor
    from ega.bench.protocols import Round

Progress = Callable[[dict[str, Any], int, int], None]

SUFFIX = ".summary.json"


def summary_path(job: Round) -> Path:
    """Where a round's summary goes: beside its memory."""
    return Path(job.memory + SUFFIX)


def done(job: Round) -> dict[str, Any] | None:
    """The summary of a finished round, or None (not run, interrupted or failed)."""
    path = summary_path(job)
    if not (path.is_file() and Path(job.memory).is_file()):
        return None
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    if "error" in summary or summary.get("round") != job.index:
        return None
    return dict(summary)


def record(job: Round, summary: dict[str, Any]) -> None:
    """Write a finished round's summary (temporary file, then renamed: all or nothing)."""
    if "error" in summary:
        return
    path = summary_path(job)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, path)


def run_resumable(jobs: Sequence[Round], executor: Executor,
                  progress: Progress | None = None) -> tuple[list[dict[str, Any]], int]:
    """Run the rounds of ``jobs`` that are not done; (every summary in job order, how many
    were kept from earlier). ``progress(summary, done, total)`` is called for each round run
    now; ``done`` counts the kept ones too."""
    kept = {j.index: s for j in jobs if (s := done(j)) is not None}
    todo = [j for j in jobs if j.index not in kept]
    for job in todo:
        for stale in (Path(job.memory), summary_path(job)):
            stale.unlink(missing_ok=True)
    by_index = {j.index: j for j in todo}
    finished = len(kept)

    def landed(summary: dict[str, Any], _done: int, _total: int) -> None:
        nonlocal finished
        finished += 1
        record(by_index[summary["round"]], summary)
        if progress is not None:
            progress(summary, finished, len(jobs))

    fresh = executor.run(todo, landed) if todo else []
    summaries = {**kept, **{s["round"]: s for s in fresh}}
    return [summaries[j.index] for j in jobs], len(kept)
