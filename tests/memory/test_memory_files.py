"""Memories are never mixed or damaged: one writer at a time, read-only readers that write
nothing, foreign files refused unchanged, ``--resume`` only on an existing memory."""

from __future__ import annotations

import hashlib
import sqlite3
import subprocess
import sys

import pytest
from click.testing import CliRunner

from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli
from ega.errors import InputError

RUN = dict(embodiment="bot", backend="oracle", ranker="verticality", scene="default", seed=3,
           attempt_budget=10, config={"attempts": 10}, versions={"ega": "test"})


def digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def foreign_db(path):
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL)")
    db.execute("INSERT INTO invoices (total) VALUES (12.5)")
    db.commit()
    db.close()
    return path


@pytest.mark.parametrize("args", [["memory", "stats"], ["report"], ["learn"],
                                  ["memory", "export", "--csv", "OUT"]])
def test_read_commands_refuse_a_foreign_database_and_leave_it_as_it_was(tmp_path, args):
    path = foreign_db(tmp_path / "app.db")
    before = digest(path)
    argv = [a if a != "OUT" else str(tmp_path / "csv") for a in args]
    argv = argv[:2] + [str(path)] + argv[2:] if args[0] == "memory" else argv + [str(path)]
    result = CliRunner().invoke(cli, argv)
    assert result.exit_code != 0 and "is not an ega memory" in result.output + result.stderr
    assert digest(path) == before
    assert not (tmp_path / "app.db-wal").exists()
    db = sqlite3.connect(path)
    assert db.execute("PRAGMA user_version").fetchone()[0] == 0
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
    db.close()


def test_writing_refuses_a_foreign_database_too(tmp_path):
    path = foreign_db(tmp_path / "app.db")
    before = digest(path)
    with pytest.raises(InputError, match="app.db: file: is not an ega memory .*invoices"):
        EpisodicMemory(path)
    assert digest(path) == before


def test_an_empty_file_is_not_a_memory_to_read(tmp_path):
    path = tmp_path / "empty.db"
    path.write_bytes(b"")
    with pytest.raises(InputError, match="empty.db: file: is not an ega memory"):
        EpisodicMemory(path, read_only=True)
    assert path.stat().st_size == 0


def test_a_newer_schema_is_refused_and_not_switched_to_wal(tmp_path):
    path = tmp_path / "new.db"
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE runs (id INTEGER)")
    db.execute("PRAGMA user_version=99")
    db.commit()
    db.close()
    for read_only in (True, False):
        with pytest.raises(InputError, match="new.db: user_version: schema 99"):
            EpisodicMemory(path, read_only=read_only)
    db = sqlite3.connect(path)
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
    db.close()


def test_a_reader_reads_what_a_writer_wrote_without_writing(tmp_path):
    path = tmp_path / "m.db"
    with EpisodicMemory(path) as memory:
        run = memory.start_run(**RUN)
        memory.finish_run(run)
    before = digest(path)
    with EpisodicMemory(path, read_only=True) as memory:
        assert [r.id for r in memory.runs()] == [run]
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            memory.start_run(**RUN)
    assert digest(path) == before


def test_a_second_writer_is_refused_while_the_first_holds_the_memory(tmp_path):
    path = tmp_path / "m.db"
    with EpisodicMemory(path):
        # another process (a second `ega run --resume` on the same file)
        code = ("import sys; from ega.behaviour.memory import EpisodicMemory; "
                "from ega.errors import InputError\ntry:\n    EpisodicMemory(sys.argv[1])\n"
                "except InputError as e:\n"
                "    print(e); sys.exit(3)")
        other = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                               text=True)
        assert other.returncode == 3 and "another ega process is writing to it" in other.stdout
        with pytest.raises(InputError, match="m.db: lock: another ega process"):
            EpisodicMemory(path)  # also in the same process
        with EpisodicMemory(path, read_only=True) as reader:  # readers are welcome
            assert reader.runs() == []
    with EpisodicMemory(path):  # released on close
        pass


def test_resume_needs_an_existing_memory(tmp_path):
    path = tmp_path / "missing.db"
    with pytest.raises(InputError, match="missing.db: file: does not exist"):
        EpisodicMemory(path, create=False)
    assert not path.exists()
    result = CliRunner().invoke(cli, ["run", "--embodiment", "rx60_parallel", "--backend",
                                      "oracle", "--memory", str(path), "--resume"])
    assert result.exit_code != 0 and "does not exist" in result.output + result.stderr
    assert not path.exists()


def test_a_full_disk_is_one_line_and_keeps_what_was_recorded(tmp_path, monkeypatch):
    real = EpisodicMemory.__init__

    def small_disk(self, path, **kw):  # SQLite's own "database or disk is full"
        real(self, path, **kw)
        if not self.read_only:
            self.db.execute("PRAGMA max_page_count=60")  # 240 KB: a capture does not fit

    monkeypatch.setattr(EpisodicMemory, "__init__", small_disk)
    path = tmp_path / "m.db"
    result = CliRunner().invoke(cli, ["run", "--embodiment", "rx60_parallel", "--backend",
                                      "oracle", "--attempts", "2", "--memory", str(path)])
    assert result.exit_code == 1, (result.output, result.exception)
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    lines = [line for line in result.stderr.splitlines() if line.startswith("ega: error")]
    assert len(lines) == 1 and "the disk is full" in lines[0] and "--resume" in lines[0]
    monkeypatch.undo()
    with EpisodicMemory(path, read_only=True) as memory:
        [run] = memory.runs()  # the run's start was recorded and is intact
        assert not run.finished and run.attempts == 0


@pytest.fixture(scope="module")
def memory_bytes(tmp_path_factory) -> bytes:
    path = tmp_path_factory.mktemp("mem") / "m.db"
    memory = EpisodicMemory(path)
    memory.finish_run(memory.start_run(**RUN))
    memory.close()
    return path.read_bytes()


def test_a_damaged_memory_file_is_one_line_exit_2_and_left_unchanged(tmp_path, memory_bytes):
    """Property test (hypothesis) over byte-level damage: flipped bytes, truncation."""
    from fuzzing import damaged
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def check(data):
        b = damaged(data, memory_bytes, max_flips=8, min_flips=1)
        path = tmp_path / "damaged.db"
        for stale in tmp_path.glob("damaged.db*"):
            stale.unlink()
        path.write_bytes(bytes(b))
        result = CliRunner().invoke(cli, ["memory", "stats", str(path)])
        assert result.exception is None or isinstance(result.exception, SystemExit), \
            result.exception
        if result.exit_code != 0:
            assert result.exit_code == 2
            lines = [ln for ln in result.output.splitlines() if ln.strip()]
            assert len(lines) == 1 and "damaged.db" in lines[0], lines
        assert path.read_bytes() == bytes(b)

    check()
