"""The episodic memory: every run, capture, hypothesis and attempt in one SQLite file.

Durability: WAL journal, ``synchronous=NORMAL``; each capture (with its hypotheses) and each
attempt is written in one transaction, so a run killed at any moment (``kill -9``) loses at most
the attempt in flight, and ``--resume`` continues from what is stored. The schema is documented
in ``docs/memory.md`` and versioned (``PRAGMA user_version``).
"""

from __future__ import annotations

import csv
import functools
import json
import sqlite3
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.camera import CameraModel
from ega.errors import InputError
from ega.geometry.oppositions import SENSE_NAMES, Oppositions
from ega.learning.features import FEATURE_NAMES
from ega.outcome import LABELS
from ega.surfaces import SeenSurface, decode_depth, encode_depth

SCHEMA_VERSION = 2
"""Sensed attempt labels; ``aborted`` = the attempt could not be carried out (no IK on the way,
a diverging simulation): not a grasp outcome, left out of learning."""

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    started REAL NOT NULL,           -- unix time [s]
    finished REAL,                   -- unix time [s], NULL while running or if killed
    embodiment TEXT NOT NULL,
    backend TEXT NOT NULL,
    ranker TEXT NOT NULL,
    scene TEXT NOT NULL,
    seed INTEGER NOT NULL,
    attempt_budget INTEGER NOT NULL,
    config TEXT NOT NULL,            -- JSON: every run option
    versions TEXT NOT NULL           -- JSON: ega and library versions
);
CREATE TABLE IF NOT EXISTS captures (
    id INTEGER PRIMARY KEY,
    run_id INTEGER NOT NULL REFERENCES runs(id),
    seq INTEGER NOT NULL,            -- 0, 1, ... within the run
    time REAL NOT NULL,
    camera TEXT NOT NULL,            -- JSON: {"position": [..], "optical_axis": [..]}
    counts TEXT NOT NULL,            -- JSON: primitives, contours, pairs, similar pairs, ...
    filter_counts TEXT NOT NULL,     -- JSON: the paper's Table 1 for this capture
    timings TEXT NOT NULL,           -- JSON: stage -> seconds
    primitives TEXT                  -- JSON: the ega.primitives/1 document (features recompute)
);
CREATE TABLE IF NOT EXISTS hypotheses (
    id INTEGER PRIMARY KEY,
    capture_id INTEGER NOT NULL REFERENCES captures(id),
    rank INTEGER NOT NULL,           -- 0 = best by the run's ranker
    ega INTEGER NOT NULL,
    tcp TEXT NOT NULL,               -- JSON: row-major 4x4 T_world_tcp [m]
    aperture REAL NOT NULL,          -- [m]
    sense TEXT NOT NULL,             -- close | open
    parent_i INTEGER NOT NULL, parent_j INTEGER NOT NULL,
    contour_i INTEGER NOT NULL, contour_j INTEGER NOT NULL,
    score REAL NOT NULL,
    height REAL, normal_angle REAL, parent_distance REAL, camera_distance REAL,
    camera_angle REAL,               -- F1..F5 [m, rad, m, m, rad]
    verdict TEXT NOT NULL            -- accepted | outside_roi | no_room | unreachable |
                                     -- tool_collision | no_path | not_evaluated
);
CREATE TABLE IF NOT EXISTS attempts (
    id INTEGER PRIMARY KEY,
    run_id INTEGER NOT NULL REFERENCES runs(id),
    seq INTEGER NOT NULL,            -- 0, 1, ... within the run
    hypothesis_id INTEGER NOT NULL REFERENCES hypotheses(id),
    label TEXT NOT NULL,             -- sensed: successful | unstable | unsuccessful | collision |
                                     -- aborted
    reason TEXT NOT NULL,
    truth_lifted INTEGER,            -- ground truth: an object left the surface and was held
    truth_object TEXT,               -- ground truth: the object that moved most, if any
    truth TEXT NOT NULL,             -- JSON: all ground truth recorded
    sensing TEXT NOT NULL,           -- JSON: apertures, F/T residuals
    timings TEXT NOT NULL,           -- JSON: phase -> seconds
    time REAL NOT NULL,
    world_state BLOB                 -- simulator state after the attempt (float64), for --resume
);
CREATE INDEX IF NOT EXISTS hypotheses_capture ON hypotheses(capture_id);
CREATE INDEX IF NOT EXISTS attempts_run ON attempts(run_id);
""" + """CREATE TABLE IF NOT EXISTS surfaces (
    capture_id INTEGER PRIMARY KEY REFERENCES captures(id),
    source TEXT NOT NULL,            -- how the backend measured it: rendered | disparity | ...
    camera TEXT NOT NULL,            -- JSON: K, width, height, T_world_camera of the stored crop
    depth BLOB NOT NULL              -- 16-bit PNG of the depth along the optical axis [mm]
);
"""
MIGRATIONS = {1: """CREATE TABLE IF NOT EXISTS surfaces (
    capture_id INTEGER PRIMARY KEY REFERENCES captures(id),
    source TEXT NOT NULL,
    camera TEXT NOT NULL,
    depth BLOB NOT NULL
);
PRAGMA user_version=2;"""}
"""Schema version → the script that brings a file of that version to the next."""


def _dumps(value: Any) -> str:
    return json.dumps(value, allow_nan=True, default=_plain)


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _num(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)


@dataclass(frozen=True)
class RunInfo:
    """One stored run and how far it got."""

    id: int
    embodiment: str
    backend: str
    ranker: str
    scene: str
    seed: int
    attempt_budget: int
    attempts: int
    captures: int
    finished: bool
    config: dict[str, Any]


@functools.cache
def _expected_columns() -> dict[str, tuple[str, ...]]:
    """Table → column names of the current schema."""
    db = sqlite3.connect(":memory:")
    db.executescript(SCHEMA)
    out = {t: tuple(r[1] for r in db.execute(f"PRAGMA table_info({t})"))
           for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    db.close()
    return out


def _damage(db: sqlite3.Connection, tables: set[str]) -> str | None:
    """Why an ega memory cannot be read (SQLite's quick_check, or a table whose columns differ
    from the schema's), or None. Reads only; proportional to the file's size."""
    try:
        check = db.execute("PRAGMA quick_check(1)").fetchone()[0]
        if check != "ok":
            return f"SQLite quick_check: {' '.join(str(check).split())[:120]}"
        for table, columns in _expected_columns().items():
            if table not in tables:
                continue
            found = tuple(r[1] for r in db.execute(f"PRAGMA table_info({table})"))
            if found != columns:
                return f"table {table} has columns {' '.join(', '.join(found).split())[:120]}"
    except (sqlite3.DatabaseError, UnicodeDecodeError) as exc:
        return f"SQLite: {' '.join(str(exc).split())[:160]}"
    return None


class EpisodicMemory:
    """An episodic-memory file.

    Args:
        path: the SQLite file.
        read_only: open an existing memory for reading only (``ega memory``, ``ega report``,
            ``ega learn``): the file is never written, migrated or switched to WAL.
        create: in write mode, create the file when it does not exist (False: ``--resume``).

    A writer holds ``<path>.lock`` (an OS file lock, released when the process ends, also by
    ``kill -9``) while the memory is open: a second writer is refused with a one-line error. A
    file that is not an ega memory (a foreign SQLite database, a newer schema) is refused,
    never changed.
    """

    def __init__(self, path: str | Path, *, read_only: bool = False, create: bool = True
                 ) -> None:
        self.path = Path(path)
        self.read_only = read_only
        self._lock: Any = None
        if (read_only or not create) and not self.path.is_file():
            raise InputError(str(path), "file", "does not exist")
        if not read_only:
            self._take_lock()
        try:
            if read_only:
                self.db = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True,
                                          isolation_level=None)
            else:
                self.db = sqlite3.connect(self.path, isolation_level=None)  # explicit
            version = self.db.execute("PRAGMA user_version").fetchone()[0]
            tables = {r[0] for r in self.db.execute(
                "SELECT name FROM sqlite_master WHERE type='table'")}
        except (sqlite3.DatabaseError, UnicodeDecodeError) as exc:  # (a damaged message)
            self._release()
            raise InputError(str(path), "file", f"is not an ega memory (SQLite: "
                                                f"{' '.join(str(exc).split())[:160]})") from None
        if version not in (0, SCHEMA_VERSION, *MIGRATIONS):
            self.close()
            raise InputError(str(path), "user_version",
                             f"schema {version}; this ega reads schema {SCHEMA_VERSION}")
        if (version == 0 and tables) or (version and "runs" not in tables):
            self.close()
            raise InputError(str(path), "file", "is not an ega memory (it holds other tables: "
                             f"{', '.join(sorted(tables))})")
        if version:
            problem = _damage(self.db, tables)
            if problem:
                self.close()
                raise InputError(str(path), "file", f"is damaged or not an ega memory "
                                                    f"({problem})")
        if read_only:
            if version == 0:
                self.close()
                raise InputError(str(path), "file", "is not an ega memory (empty)")
            return
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.execute("PRAGMA foreign_keys=ON")
        if version == 0:  # executescript commits on its own: a script of idempotent CREATEs
            self.db.executescript(SCHEMA + f"PRAGMA user_version={SCHEMA_VERSION};")
        while version in MIGRATIONS:  # older files gain the new tables, nothing else changes
            self.db.executescript(MIGRATIONS[version])
            version = self.db.execute("PRAGMA user_version").fetchone()[0]

    def _take_lock(self) -> None:
        from filelock import FileLock, Timeout

        lock = FileLock(str(self.path) + ".lock", timeout=0)
        try:
            lock.acquire()
        except Timeout:
            raise InputError(str(self.path), "lock", f"another ega process is writing to it "
                             f"({lock.lock_file} is held)") from None
        self._lock = lock

    def _release(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def close(self) -> None:
        """Close the file (and release the writer's lock)."""
        try:
            if hasattr(self, "db"):
                self.db.close()
        finally:
            self._release()

    def __enter__(self) -> EpisodicMemory:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        """One atomic write: everything inside lands, or nothing."""
        self.db.execute("BEGIN IMMEDIATE")
        try:
            yield self.db
        except BaseException:
            if self.db.in_transaction:  # SQLite already rolled back after e.g. a full disk
                self.db.execute("ROLLBACK")
            raise
        self.db.execute("COMMIT")

    # --- writing ----------------------------------------------------------------------------

    def start_run(self, *, embodiment: str, backend: str, ranker: str, scene: str, seed: int,
                  attempt_budget: int, config: dict[str, Any],
                  versions: dict[str, str]) -> int:
        """Record a new run; returns its id."""
        with self.transaction() as db:
            cur = db.execute(
                "INSERT INTO runs (started, embodiment, backend, ranker, scene, seed, "
                "attempt_budget, config, versions) VALUES (?,?,?,?,?,?,?,?,?)",
                (time.time(), embodiment, backend, ranker, scene, seed, attempt_budget,
                 _dumps(config), _dumps(versions)))
            return int(cur.lastrowid or 0)

    def finish_run(self, run_id: int) -> None:
        """Mark a run as finished."""
        with self.transaction() as db:
            db.execute("UPDATE runs SET finished=? WHERE id=?", (time.time(), run_id))

    def add_capture(self, run_id: int, *, camera: dict[str, Any], counts: dict[str, int],
                    filter_counts: dict[str, int], timings: dict[str, float],
                    grasps: Oppositions, scores: NDArray, features: NDArray,
                    verdicts: Sequence[str], primitives: dict[str, Any] | None = None,
                    surface: SeenSurface | None = None) -> tuple[int, list[int]]:
        """Store a capture and its ranked hypotheses (``grasps`` best first) in one
        transaction, with the backend's seen ``surface`` (best cropped to the region of
        interest: :func:`crop_surface`); returns the capture id and the hypothesis ids in the
        same order."""
        with self.transaction() as db:
            seq = db.execute("SELECT COUNT(*) FROM captures WHERE run_id=?",
                             (run_id,)).fetchone()[0]
            cur = db.execute(
                "INSERT INTO captures (run_id, seq, time, camera, counts, filter_counts, "
                "timings, primitives) VALUES (?,?,?,?,?,?,?,?)",
                (run_id, seq, time.time(), _dumps(camera), _dumps(counts),
                 _dumps(filter_counts), _dumps(timings),
                 None if primitives is None else _dumps(primitives)))
            capture_id = int(cur.lastrowid or 0)
            rows = [
                (capture_id, k, int(grasps.ega[k]), _dumps(np.round(grasps.tcp[k], 9)),
                 float(grasps.aperture[k]), SENSE_NAMES[int(grasps.sense[k])],
                 int(grasps.parents[k, 0]), int(grasps.parents[k, 1]),
                 int(grasps.contours[k, 0]), int(grasps.contours[k, 1]), float(scores[k]),
                 *(_num(v) for v in features[k]), str(verdicts[k]))
                for k in range(len(grasps))
            ]
            insert = (
                "INSERT INTO hypotheses (capture_id, rank, ega, tcp, aperture, sense, parent_i, "
                "parent_j, contour_i, contour_j, score, height, normal_angle, parent_distance, "
                "camera_distance, camera_angle, verdict) "
                "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)")
            ids = [int(db.execute(insert, row).lastrowid or 0) for row in rows]
            if surface is not None:
                db.execute("INSERT INTO surfaces (capture_id, source, camera, depth) "
                           "VALUES (?,?,?,?)", (capture_id, *_surface_row(surface)))
        return capture_id, ids

    def surface(self, capture_id: int) -> SeenSurface | None:
        """The surface stored with a capture (its crop around the region of interest), or
        None."""
        try:
            row = self.db.execute("SELECT source, camera, depth FROM surfaces "
                                  "WHERE capture_id=?", (capture_id,)).fetchone()
        except sqlite3.OperationalError:  # a schema-1 file opened read-only: no surfaces
            return None
        if row is None:
            return None
        cam = json.loads(row[1])
        camera = CameraModel(np.array(cam["K"]), int(cam["width"]), int(cam["height"]),
                             np.array(cam["T_world_camera"]))
        return SeenSurface(decode_depth(row[2]), camera, row[0])

    def record_attempt(self, run_id: int, hypothesis_id: int, *, label: str, reason: str,
                       truth: dict[str, Any], sensing: dict[str, Any],
                       timings: dict[str, float], world_state: NDArray | None = None) -> int:
        """Store one attempt (one transaction); returns its sequence number in the run.
        ``world_state``: the simulator's full state after the attempt (for ``--resume``)."""
        if label not in LABELS:
            raise ValueError(f"unknown label {label!r}; valid: {', '.join(LABELS)}")
        with self.transaction() as db:
            seq = db.execute("SELECT COUNT(*) FROM attempts WHERE run_id=?",
                             (run_id,)).fetchone()[0]
            lifted = truth.get("lifted")
            db.execute(
                "INSERT INTO attempts (run_id, seq, hypothesis_id, label, reason, truth_lifted, "
                "truth_object, truth, sensing, timings, time, world_state) "
                "VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
                (run_id, seq, hypothesis_id, label, reason,
                 None if lifted is None else int(bool(lifted)), truth.get("object"),
                 _dumps(truth), _dumps(sensing), _dumps(timings), time.time(),
                 None if world_state is None else np.asarray(world_state, "<f8").tobytes()))
        return int(seq)

    # --- reading ----------------------------------------------------------------------------

    def runs(self) -> list[RunInfo]:
        """Every stored run, oldest first."""
        out = []
        for row in self.db.execute(
                "SELECT id, embodiment, backend, ranker, scene, seed, attempt_budget, finished, "
                "config, (SELECT COUNT(*) FROM attempts a WHERE a.run_id=r.id), "
                "(SELECT COUNT(*) FROM captures c WHERE c.run_id=r.id) FROM runs r ORDER BY id"):
            out.append(RunInfo(id=row[0], embodiment=row[1], backend=row[2], ranker=row[3],
                               scene=row[4], seed=row[5], attempt_budget=row[6],
                               finished=row[7] is not None, config=json.loads(row[8]),
                               attempts=row[9], captures=row[10]))
        return out

    def attempts(self, run_id: int | None = None) -> list[dict[str, Any]]:
        """Attempts joined with their hypothesis (EGA type, features), in order."""
        query = (
            "SELECT a.run_id, a.seq, a.label, a.reason, a.truth_lifted, a.truth_object, h.ega, "
            "h.score, h.height, h.normal_angle, h.parent_distance, h.camera_distance, "
            "h.camera_angle, h.tcp, h.aperture FROM attempts a JOIN hypotheses h "
            "ON h.id = a.hypothesis_id")
        args: tuple = ()
        if run_id is not None:
            query += " WHERE a.run_id = ?"
            args = (run_id,)
        keys = ("run_id", "seq", "label", "reason", "truth_lifted", "truth_object", "ega",
                "score", *FEATURE_NAMES, "tcp", "aperture")
        rows = self.db.execute(query + " ORDER BY a.id", args)
        return [dict(zip(keys, row, strict=True)) for row in rows]

    def last_world_state(self, run_id: int) -> NDArray[np.float64] | None:
        """The simulator state stored with the run's last attempt, or None."""
        row = self.db.execute("SELECT world_state FROM attempts WHERE run_id=? ORDER BY seq DESC "
                              "LIMIT 1", (run_id,)).fetchone()
        return None if row is None or row[0] is None else np.frombuffer(row[0], "<f8").copy()

    def tried(self, run_id: int) -> list[dict[str, Any]]:
        """The run's attempts with their hypothesis' TCP (to avoid repeating a failed grasp)."""
        return [{**r, "tcp": np.array(json.loads(r["tcp"]))} for r in self.attempts(run_id)]

    def stats(self) -> dict[str, Any]:
        """Counts per run: attempts by sensed label, by EGA type, and against ground truth."""
        runs = []
        for run in self.runs():
            rows = self.attempts(run.id)
            by_label = {label: sum(r["label"] == label for r in rows) for label in LABELS}
            by_ega = {}
            for ega in sorted({r["ega"] for r in rows}):
                sub = [r for r in rows if r["ega"] == ega]
                by_ega[str(ega)] = {label: sum(r["label"] == label for r in sub)
                                    for label in LABELS}
            truth = {label: {"lifted": sum(r["label"] == label and r["truth_lifted"] == 1
                                           for r in rows),
                             "not_lifted": sum(r["label"] == label and r["truth_lifted"] == 0
                                               for r in rows)}
                     for label in LABELS}
            runs.append({"id": run.id, "embodiment": run.embodiment, "backend": run.backend,
                         "ranker": run.ranker, "scene": run.scene, "seed": run.seed,
                         "attempts": run.attempts, "budget": run.attempt_budget,
                         "captures": run.captures, "finished": run.finished,
                         "labels": by_label, "by_ega": by_ega, "truth": truth})
        return {"format": "ega.behaviour.memory-stats/1", "file": str(self.path), "runs": runs}

    def export_csv(self, directory: str | Path) -> list[Path]:
        """Write every table as ``<table>.csv`` into ``directory``; returns the files."""
        out_dir = Path(directory)
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for table in ("runs", "captures", "hypotheses", "attempts"):
            cur = self.db.execute(f"SELECT * FROM {table} ORDER BY id")  # noqa: S608
            path = out_dir / f"{table}.csv"
            with path.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh)
                writer.writerow([d[0] for d in cur.description])
                writer.writerows(cur)
            written.append(path)
        return written


def _surface_row(surface: SeenSurface) -> tuple[str, str, bytes]:
    c = surface.camera
    camera = {"K": c.K, "width": c.width, "height": c.height,
              "T_world_camera": c.T_world_camera}
    return surface.source, _dumps(camera), encode_depth(surface.depth)


def crop_surface(surface: SeenSurface, window: tuple[int, int, int, int] | None
                 ) -> SeenSurface:
    """The part of ``surface`` inside the pixel ``window`` (u0, v0, u1, v1), as the image of a
    camera whose principal point moved with the crop (the whole surface for None)."""
    if window is None:
        return surface
    c = surface.camera
    u0, v0 = max(0, window[0]), max(0, window[1])
    u1, v1 = min(c.width, window[2]), min(c.height, window[3])
    if u1 <= u0 or v1 <= v0:
        return surface
    K = c.K.copy()
    K[0, 2] -= u0
    K[1, 2] -= v0
    return SeenSurface(surface.depth[v0:v1, u0:u1], CameraModel(K, u1 - u0, v1 - v0,
                                                                 c.T_world_camera),
                       surface.source)
