"""Where a bench's rounds run: an :class:`Executor` takes :class:`~ega.bench.protocols.Round`
specs and gives back their summaries, each round in a fresh interpreter.

- ``local`` (:class:`LocalExecutor`): a ``spawn`` pool of ``workers`` processes with
  ``maxtasksperchild=1``; each round writes its memory file in place.
- ``ray`` (:class:`RayExecutor`): each round a Ray task declaring ``num_cpus=1``, on a local Ray
  instance of ``workers`` CPUs or on the cluster at ``address``. The task runs the round in a
  subprocess (``python -m ega.bench.worker``; Ray reuses its worker processes) in a scratch
  directory on its node and returns the summary and the memory file's bytes; the driver writes
  the memory where the local executor would have (through
  :func:`ega.behaviour.merge.merge_memories` into the fresh file, so it lands whole or not at
  all). A task lost with its node is retried by Ray (``max_retries``) and then resubmitted by the
  driver (``resubmits``); each round's result is landed once, whichever attempt delivered it.

Ray is an optional extra (``pip install -e ".[ray]"``).
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import sqlite3
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

from ega.bench.protocols import Round
from ega.errors import EgaError

Progress = Callable[[dict[str, Any], int, int], None]
EXECUTORS = {
    "local": "fresh spawn processes on this machine, --workers at a time",
    "ray": "one Ray task per round, on a local Ray instance or the cluster at --address",
}
RAY_EXTRA = 'pip install -e ".[ray]"'


class Executor(Protocol):
    """Runs rounds, each in a fresh interpreter; :meth:`run` returns summaries in job order."""

    name: str
    workers: int

    def run(self, jobs: Sequence[Round], progress: Progress | None = None
            ) -> list[dict[str, Any]]:
        """Run ``jobs``; ``progress(summary, done, total)`` as each finishes."""
        ...

    def close(self) -> None:
        """Release what the executor started (processes, a Ray instance)."""
        ...


class LocalExecutor:
    """``workers`` fresh ``spawn`` processes at a time, one round each."""

    name = "local"

    def __init__(self, workers: int = 1) -> None:
        self.workers = max(1, workers)

    def run(self, jobs: Sequence[Round], progress: Progress | None = None
            ) -> list[dict[str, Any]]:
        """Run ``jobs`` in a pool with ``maxtasksperchild=1``."""
        from ega.bench.runner import run_round_guarded

        if not jobs:
            return []
        ctx = multiprocessing.get_context("spawn")
        results: list[dict[str, Any]] = []
        with ctx.Pool(processes=min(self.workers, len(jobs)), maxtasksperchild=1) as pool:
            for done, summary in enumerate(pool.imap_unordered(run_round_guarded, jobs,
                                                               chunksize=1), 1):
                results.append(summary)
                if progress is not None:
                    progress(summary, done, len(jobs))
        return sorted(results, key=lambda s: s["round"])

    def close(self) -> None:
        """Nothing to release (each pool ends with its :meth:`run`)."""

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class RayExecutor:
    """Each round a Ray task (``num_cpus=1``) on a local instance or an existing cluster.

    Args:
        workers: CPUs of the local Ray instance. With ``address`` the cluster's CPUs decide
            how many rounds run at once, and ``workers`` becomes their number when connected.
        address: an existing cluster (``HOST:PORT`` of its head, or ``auto``); None starts a
            local instance for this executor and stops it in :meth:`close`.
        max_retries: Ray's retries of a task whose worker or node died.
        resubmits: the driver's resubmissions of a round whose task still failed.
    """

    name = "ray"

    def __init__(self, workers: int = 1, address: str | None = None, max_retries: int = 3,
                 resubmits: int = 2) -> None:
        self.workers = max(1, workers)
        self.address = address
        self.max_retries = max_retries
        self.resubmits = resubmits
        self._started = False
        self._remote: Any = None

    def _ray(self) -> Any:
        ray = import_ray()
        if not ray.is_initialized():
            try:
                if self.address:
                    ray.init(address=self.address, log_to_driver=False)
                else:
                    ray.init(address="local", num_cpus=self.workers,  # never a running one
                             include_dashboard=False, log_to_driver=False)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                what = (f"--address: could not connect to the Ray cluster at {self.address}"
                        if self.address else "could not start a local Ray instance")
                raise EgaError(f"{what}: {' '.join(str(exc).split())[:200]}") from None
            self._started = True
            if self.address:  # what bench.json records as workers: the cluster's CPUs now
                self.workers = int(ray.cluster_resources().get("CPU", 0)) or self.workers
        if self._remote is None:
            self._remote = ray.remote(num_cpus=1, max_retries=self.max_retries)(ray_round)
        return ray

    def run(self, jobs: Sequence[Round], progress: Progress | None = None
            ) -> list[dict[str, Any]]:
        """Submit every round, land each result once as it arrives."""
        from ega.bench.runner import failed_summary

        if not jobs:
            return []
        ray = self._ray()
        pending: dict[Any, tuple[Round, int]] = {}

        def submit(job: Round, tries: int) -> None:
            pending[self._remote.remote(job.to_spec(), needed_files(job))] = (job, tries)

        for job in jobs:
            submit(job, 0)
        results: list[dict[str, Any]] = []
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                job, tries = pending.pop(ref)
                try:
                    shipped = ray.get(ref)
                except ray.exceptions.RayError as exc:
                    if tries < self.resubmits:
                        submit(job, tries + 1)
                        continue
                    shipped = {"summary": failed_summary(
                        job, f"ray: {type(exc).__name__}: {' '.join(str(exc).split())}"),
                        "memory": None}
                del ref
                summary = land(job, shipped)
                results.append(summary)
                if progress is not None:
                    progress(summary, len(results), len(jobs))
        return sorted(results, key=lambda s: s["round"])

    def close(self) -> None:
        """Stop the local Ray instance (or disconnect from the cluster)."""
        if self._started:
            import_ray().shutdown()
            self._started = False
            self._remote = None

    def __enter__(self) -> RayExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def import_ray() -> Any:
    """The ``ray`` module, or a one-line error naming the extra."""
    try:
        import ray
    except ImportError:
        raise EgaError(f"--executor ray needs Ray, an optional extra of ega: {RAY_EXTRA}"
                       ) from None
    return ray


def make_executor(name: str, workers: int = 1, address: str | None = None
                  ) -> LocalExecutor | RayExecutor:
    """The executor ``name`` (:data:`EXECUTORS`)."""
    if name == "local":
        if address:
            raise EgaError("--address applies to --executor ray only")
        return LocalExecutor(workers)
    if name == "ray":
        import_ray()  # fail before any round is planned
        return RayExecutor(workers, address)
    from ega.errors import UnknownNameError

    raise UnknownNameError("executor", name, EXECUTORS)


# --- the Ray side: one round on a worker node, and its landing on the driver ------------------

def needed_files(job: Round) -> dict[str, bytes]:
    """Files on the driver that the round reads (a learned ranker's model): path → bytes."""
    name, _, argument = job.ranker.partition(":")
    if name != "learned" or not argument:
        return {}
    path = argument.split(",")[0]
    return {path: Path(path).read_bytes()} if Path(path).is_file() else {}


def ray_round(spec: dict[str, Any], files: dict[str, bytes]) -> dict[str, Any]:
    """Run one round (a :meth:`Round.to_spec`) in a subprocess inside a scratch directory:
    ``{"summary": ..., "memory": bytes or None, "node": hostname}``.

    Relative paths (the memory, ``files``) are recreated under the scratch directory, which is
    the subprocess' working directory, so the round records the same paths as with the local
    executor; an absolute memory path is replaced by a scratch file of the same name; an
    absolute model path must hold the same file on this node (a shared filesystem)."""
    import socket

    from ega.bench.protocols import round_from_spec
    from ega.bench.runner import failed_summary

    job = round_from_spec(spec)
    node = socket.gethostname()
    with tempfile.TemporaryDirectory(prefix="ega-round-") as scratch:
        root = Path(scratch)
        for name, data in files.items():
            path = Path(name)
            if path.is_absolute():
                if not path.is_file() or _sha(path.read_bytes()) != _sha(data):
                    return {"summary": failed_summary(job, f"{name}: not on node {node} (use a "
                                                      "relative --out or a shared filesystem)"),
                            "memory": None, "node": node}
                continue
            (root / path).parent.mkdir(parents=True, exist_ok=True)
            (root / path).write_bytes(data)
        memory = Path(job.memory)
        if memory.is_absolute():
            spec = {**spec, "memory": str(root / memory.name)}
        local_memory = Path(spec["memory"]) if memory.is_absolute() else root / memory
        spec_file, summary_file = root / "round.json", root / "summary.json"
        spec_file.write_text(json.dumps(spec), encoding="utf-8")
        with (root / "round.log").open("wb") as log:
            code = subprocess.call(
                [sys.executable, "-m", "ega.bench.worker", str(spec_file), str(summary_file)],
                cwd=root, stdout=log, stderr=subprocess.STDOUT,
                env={**os.environ, "EGA_PARENT_PID": str(os.getpid())})
        if code == 0 and summary_file.is_file():
            summary = json.loads(summary_file.read_text(encoding="utf-8"))
        else:
            tail = (root / "round.log").read_text(errors="replace").strip().splitlines()
            summary = failed_summary(job, f"round process exited with {code} on {node}: "
                                          f"{tail[-1] if tail else 'no output'}")
        return {"summary": summary, "memory": _serialised(local_memory), "node": node}


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _serialised(memory: Path) -> bytes | None:
    """The memory file as one self-contained SQLite image (its WAL folded in), or None."""
    if not memory.is_file():
        return None
    db = sqlite3.connect(memory)
    try:
        db.execute("PRAGMA journal_mode=DELETE")
        return db.serialize()
    finally:
        db.close()


def land(job: Round, shipped: dict[str, Any]) -> dict[str, Any]:
    """Write a round's shipped memory to ``job.memory`` (replacing an earlier file, as
    :func:`~ega.bench.runner.run_round` does) and return its summary naming that file."""
    from ega.behaviour.merge import merge_memories

    memory = Path(job.memory)
    memory.parent.mkdir(parents=True, exist_ok=True)
    for suffix in ("", "-wal", "-shm"):
        Path(str(memory) + suffix).unlink(missing_ok=True)
    data = shipped.get("memory")
    if data:
        received = memory.parent / f".{memory.name}.received"
        received.write_bytes(data)
        try:
            merge_memories(memory, [received])
        finally:
            for suffix in ("", "-wal", "-shm"):
                Path(str(received) + suffix).unlink(missing_ok=True)
    summary = dict(shipped["summary"])
    summary["memory"] = job.memory
    return summary


__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "RAY_EXTRA", "RayExecutor",
           "import_ray", "land", "make_executor", "needed_files", "ray_round"]
