"""Merge episodic memories into one file (``ega memory merge OUT IN...``).

- **Runs keep their ids and provenance**: every run row is copied as it is (embodiment,
  backend, ranker, scene, seed, budget, config, versions, start and finish times) with its
  captures, hypotheses, attempts and surfaces. A file's runs keep their ids when none of them is
  taken in OUT; otherwise that file's rows are shifted past OUT's largest ids and each shifted
  run records where it came from in its config: ``"origin": {"run_id": <id>, "file": <path>}``
  (kept through later merges).
- **Identity**: a run is its original id (``origin.run_id``, or its id) plus its provenance
  (:data:`IDENTITY_COLUMNS` and the config without ``origin``); ``started`` is a unix time to
  the microsecond, so two executions of the same options are two runs, and the same run
  merged twice is refused with a one-line error (nothing is written).
- **Atomic**: OUT (when it exists) is copied into a temporary file next to it, the inputs are
  added there, and the file is renamed over OUT; a crash leaves OUT as it was. OUT's writer lock
  (``OUT.lock``, as :class:`~ega.behaviour.memory.EpisodicMemory` takes it) is held throughout.
"""

from __future__ import annotations

import json
import os
import sqlite3
import stat
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ega.behaviour.memory import MIGRATIONS, SCHEMA, SCHEMA_VERSION, EpisodicMemory
from ega.errors import EgaError, InputError

IDENTITY_COLUMNS = ("started", "embodiment", "backend", "ranker", "scene", "seed",
                    "attempt_budget")
"""The run columns that, with the original id and the config, identify a run."""
_RUN_COLUMNS = ("id", "started", "finished", "embodiment", "backend", "ranker", "scene", "seed",
                "attempt_budget", "config", "versions")


@dataclass(frozen=True)
class MergedRun:
    """One run copied into OUT: its file, its id there and its id in OUT."""

    source: str
    source_id: int
    id: int


@dataclass(frozen=True)
class MergeResult:
    """What a merge added to ``out``."""

    out: Path
    runs: list[MergedRun]
    captures: int
    attempts: int
    total_runs: int

    def to_json(self) -> dict[str, Any]:
        """Plain values (``ega memory merge --json``)."""
        return {"format": "ega.memory-merge/1", "out": str(self.out),
                "runs": [vars(r) for r in self.runs], "captures": self.captures,
                "attempts": self.attempts, "total_runs": self.total_runs}


def run_identity(row: dict[str, Any]) -> tuple[Any, ...]:
    """The identity of a ``runs`` row (a dict of :data:`_RUN_COLUMNS`): original id +
    provenance."""
    config = json.loads(row["config"])
    origin = config.pop("origin", None)
    first_id = origin["run_id"] if isinstance(origin, dict) and "run_id" in origin else row["id"]
    return (int(first_id), *(row[c] for c in IDENTITY_COLUMNS),
            json.dumps(config, sort_keys=True))


def merge_memories(out: str | Path, inputs: Sequence[str | Path]) -> MergeResult:
    """Add the runs of ``inputs`` to the memory ``out`` (created when missing); atomic, and
    refused with an :class:`~ega.errors.InputError` naming the run when a run is already
    there (see the module docstring)."""
    out = Path(out)
    paths = [Path(p) for p in inputs]
    if not paths:
        raise EgaError("memory merge needs at least one input memory")
    for p in paths:
        with EpisodicMemory(p, read_only=True):  # refuses a missing, foreign or damaged file
            pass
        if out.exists() and p.resolve() == out.resolve():
            raise InputError(str(p), "input", f"is the output {out}; name it once, as OUT")
    out.parent.mkdir(parents=True, exist_ok=True)
    lock = _lock(out)
    try:
        tmp = out.parent / f".{out.name}.{uuid.uuid4().hex[:12]}.merging"
        os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))  # umask applies
        try:
            if out.exists():  # the merged file keeps OUT's permissions
                os.chmod(tmp, stat.S_IMODE(out.stat().st_mode))
            result = _merge_into(tmp, out, paths)
            os.replace(tmp, out)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        _fsync_dir(out.parent)
    finally:
        lock.release()
    return result


def _lock(out: Path) -> Any:
    from filelock import FileLock, Timeout

    lock = FileLock(str(out) + ".lock", timeout=0)
    try:
        lock.acquire()
    except Timeout:
        raise InputError(str(out), "lock", f"another ega process is writing to it "
                         f"({lock.lock_file} is held)") from None
    return lock


def _merge_into(tmp: Path, out: Path, paths: list[Path]) -> MergeResult:
    """Copy ``out`` (or a fresh memory) into ``tmp`` and add ``paths`` there."""
    dst = sqlite3.connect(tmp, isolation_level=None)
    try:
        if out.exists():
            with EpisodicMemory(out, read_only=True):  # an ega memory, or a one-line error
                pass
            _settle_wal(out)
            src = sqlite3.connect(f"{out.resolve().as_uri()}?mode=ro", uri=True)
            try:
                src.backup(dst)
            finally:
                src.close()
            dst.execute("PRAGMA journal_mode=DELETE")
        else:
            dst.executescript(SCHEMA + f"PRAGMA user_version={SCHEMA_VERSION};")
        version = dst.execute("PRAGMA user_version").fetchone()[0]
        while version in MIGRATIONS:  # an older OUT gains the new tables, as a writer does
            dst.executescript(MIGRATIONS[version])
            version = dst.execute("PRAGMA user_version").fetchone()[0]
        dst.execute("PRAGMA foreign_keys=ON")
        dst.execute("PRAGMA synchronous=FULL")
        seen = {run_identity(r): (str(out), r["id"]) for r in _runs(dst, "main")}
        merged: list[MergedRun] = []
        captures = attempts = 0
        for path in paths:
            added, n_caps, n_att = _add(dst, path, seen)
            merged += added
            captures += n_caps
            attempts += n_att
        problems = dst.execute("PRAGMA foreign_key_check").fetchall()
        if problems:  # the inputs were ega memories, so this is a bug, never a user's file
            raise EgaError(f"memory merge broke {len(problems)} references (first: "
                           f"{problems[0]}); {out} is unchanged")
        total = dst.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    finally:
        dst.close()
    return MergeResult(out, merged, captures, attempts, int(total))


def _settle_wal(out: Path) -> None:
    """Fold a WAL left next to ``out`` (by a killed writer) into it, so the file renamed over
    ``out`` never meets a stale WAL."""
    wal = Path(str(out) + "-wal")
    if not wal.exists() or wal.stat().st_size == 0:
        return
    db = sqlite3.connect(out, isolation_level=None)
    try:
        busy = db.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()[0]
    finally:
        db.close()
    if busy or (wal.exists() and wal.stat().st_size):
        raise InputError(str(out), "file", "is being read (its WAL could not be checkpointed); "
                         "merge again when the readers are done")


def _runs(db: sqlite3.Connection, schema: str) -> list[dict[str, Any]]:
    rows = db.execute(f"SELECT {', '.join(_RUN_COLUMNS)} FROM {schema}.runs ORDER BY id")
    return [dict(zip(_RUN_COLUMNS, r, strict=True)) for r in rows]


def _columns(db: sqlite3.Connection, table: str) -> list[str]:
    return [r[1] for r in db.execute(f"PRAGMA main.table_info({table})")]


def _offset(db: sqlite3.Connection, table: str, key: str = "id") -> int:
    """0 when none of the input's ``table`` ids is taken in OUT, else OUT's largest id."""
    clash = db.execute(f"SELECT 1 FROM src.{table} WHERE {key} IN "  # noqa: S608
                       f"(SELECT {key} FROM main.{table}) LIMIT 1").fetchone()
    if clash is None:
        return 0
    return int(db.execute(f"SELECT COALESCE(MAX({key}), 0) FROM main.{table}").fetchone()[0])


def _add(db: sqlite3.Connection, path: Path, seen: dict[tuple[Any, ...], tuple[str, int]]
         ) -> tuple[list[MergedRun], int, int]:
    """Copy every run of ``path`` (attached read-only) into ``db``, in one transaction."""
    db.execute("ATTACH DATABASE ? AS src", (f"{path.resolve().as_uri()}?mode=ro",))
    try:
        runs = _runs(db, "src")
        for r in runs:
            ident = run_identity(r)
            if ident in seen:
                where, at = seen[ident]
                raise InputError(str(path), f"run {r['id']}", f"is already in {where} as run "
                                 f"{at} (same run id and provenance: embodiment, scene, seed, "
                                 "start time, config); nothing was merged")
            seen[ident] = (str(path), r["id"])
        has_surfaces = db.execute("SELECT 1 FROM src.sqlite_master WHERE type='table' AND "
                                  "name='surfaces'").fetchone() is not None
        db.execute("BEGIN IMMEDIATE")
        try:
            run_off = _offset(db, "runs")
            cap_off = _offset(db, "captures")
            hyp_off = _offset(db, "hypotheses")
            att_off = _offset(db, "attempts")
            merged = []
            for r in runs:
                config = r["config"]
                if run_off:
                    cfg = json.loads(config)
                    cfg.setdefault("origin", {"run_id": r["id"], "file": str(path.resolve())})
                    config = json.dumps(cfg, allow_nan=True)
                db.execute(f"INSERT INTO main.runs ({', '.join(_RUN_COLUMNS)}) VALUES "
                           f"({', '.join('?' * len(_RUN_COLUMNS))})",
                           (r["id"] + run_off, *(r[c] for c in _RUN_COLUMNS[1:9]), config,
                            r["versions"]))
                merged.append(MergedRun(str(path), r["id"], r["id"] + run_off))
            shifts = {"captures": {"id": cap_off, "run_id": run_off},
                      "hypotheses": {"id": hyp_off, "capture_id": cap_off},
                      "attempts": {"id": att_off, "run_id": run_off,
                                   "hypothesis_id": hyp_off}}
            if has_surfaces:
                shifts["surfaces"] = {"capture_id": cap_off}
            for table, shift in shifts.items():
                cols = _columns(db, table)
                picked = ", ".join(f"{c} + {shift[c]:d}" if c in shift else c for c in cols)
                db.execute(f"INSERT INTO main.{table} ({', '.join(cols)}) "  # noqa: S608
                           f"SELECT {picked} FROM src.{table} ORDER BY "
                           f"{'capture_id' if table == 'surfaces' else 'id'}")
            n_caps = db.execute("SELECT COUNT(*) FROM src.captures").fetchone()[0]
            n_att = db.execute("SELECT COUNT(*) FROM src.attempts").fetchone()[0]
        except BaseException:
            db.execute("ROLLBACK")
            raise
        db.execute("COMMIT")
    finally:
        db.execute("DETACH DATABASE src")
    return merged, int(n_caps), int(n_att)


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


__all__ = ["IDENTITY_COLUMNS", "MergeResult", "MergedRun", "merge_memories", "run_identity"]
