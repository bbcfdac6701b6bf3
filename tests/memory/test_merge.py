"""``ega memory merge``: runs keep their ids and provenance, duplicates are refused, the merge is
atomic (OUT unchanged when anything fails)."""

from __future__ import annotations

import hashlib
import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ega.behaviour import merge as merge_module
from ega.behaviour.memory import EpisodicMemory
from ega.behaviour.merge import merge_memories, run_identity
from ega.camera import CameraModel
from ega.cli import cli
from ega.errors import InputError
from ega.surfaces import SeenSurface
from tests.memory.test_memory import RUN, stored_capture


def make_memory(path: Path, runs: int = 1, scene: str = "default", attempts: int = 2) -> Path:
    """A memory of ``runs`` runs, each one capture (with a surface) and ``attempts`` attempts."""
    with EpisodicMemory(path) as memory:
        for k in range(runs):
            run = memory.start_run(**{**RUN, "scene": scene, "seed": k})
            cap, ids = stored_capture(memory, run)
            depth = np.full((4, 6), 0.5 + k, np.float32)
            K = np.array([[100.0, 0, 3], [0, 100.0, 2], [0, 0, 1]])
            memory.db.execute("INSERT INTO surfaces VALUES (?,?,?,?)", (cap, *_surface(
                SeenSurface(depth, CameraModel(K, 6, 4, np.eye(4)), "rendered"))))
            for j in range(attempts):
                memory.record_attempt(run, ids[j], label=("successful", "collision")[j % 2],
                                      reason=f"{scene} {k} {j}", truth={"lifted": j == 0},
                                      sensing={}, timings={})
            memory.finish_run(run)
    return path


def _surface(surface: SeenSurface) -> tuple:
    from ega.behaviour.memory import _surface_row

    return _surface_row(surface)


def content(path: Path) -> list[tuple]:
    """Per run: its provenance, and its attempts with their hypotheses and surfaces (no ids)."""
    db = sqlite3.connect(path)
    out = []
    for run_id, *prov in db.execute("SELECT id, started, finished, embodiment, backend, ranker, "
                                    "scene, seed, attempt_budget, versions FROM runs ORDER BY id"):
        attempts = db.execute(
            "SELECT a.seq, a.label, a.reason, a.truth, h.ega, h.tcp, h.rank, c.seq, c.counts, "
            "s.depth FROM attempts a JOIN hypotheses h ON h.id = a.hypothesis_id JOIN captures c "
            "ON c.id = h.capture_id LEFT JOIN surfaces s ON s.capture_id = c.id WHERE a.run_id=? "
            "ORDER BY a.seq", (run_id,)).fetchall()
        hyps = db.execute("SELECT COUNT(*) FROM hypotheses h JOIN captures c ON c.id = "
                          "h.capture_id WHERE c.run_id=?", (run_id,)).fetchone()[0]
        out.append((tuple(prov), attempts, hyps))
    db.close()
    return out


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_two_rounds_merge_into_a_new_file_with_their_ids_and_provenance(tmp_path):
    a = make_memory(tmp_path / "a.db", runs=2, scene="pile:1")
    b = make_memory(tmp_path / "b.db", runs=1, scene="pile:2", attempts=3)
    out = tmp_path / "merged" / "all.db"
    result = merge_memories(out, [a, b])
    assert [(Path(r.source).name, r.source_id, r.id) for r in result.runs] == [
        ("a.db", 1, 1), ("a.db", 2, 2), ("b.db", 1, 3)]
    assert (result.captures, result.attempts, result.total_runs) == (3, 7, 3)
    assert content(out) == content(a) + content(b)  # every row, in order, references intact
    with EpisodicMemory(out, read_only=True) as merged:  # a sound ega memory
        runs = merged.runs()
        assert [r.scene for r in runs] == ["pile:1", "pile:1", "pile:2"]
        assert "origin" not in runs[0].config  # kept its id: nothing to record
        assert runs[2].config["origin"] == {"run_id": 1, "file": str(b.resolve())}
        assert merged.surface(3) is not None and merged.surface(3).depth[0, 0] == 0.5
        assert [r["reason"] for r in merged.attempts(3)] == ["pile:2 0 0", "pile:2 0 1",
                                                             "pile:2 0 2"]
    db = sqlite3.connect(out)
    assert db.execute("PRAGMA foreign_key_check").fetchall() == []
    db.close()


def test_an_existing_out_gains_the_runs_and_keeps_its_own(tmp_path):
    out = make_memory(tmp_path / "out.db", runs=1, scene="complex-1")
    before = content(out)
    merge_memories(out, [make_memory(tmp_path / "b.db", scene="complex-2")])
    after = content(out)
    assert after[0] == before[0] and len(after) == 2 and after[1][0][5] == "complex-2"


def test_a_run_merged_twice_is_refused_and_nothing_is_written(tmp_path):
    a = make_memory(tmp_path / "a.db")
    b = make_memory(tmp_path / "b.db", scene="other")
    out = tmp_path / "out.db"
    merge_memories(out, [a])
    same = digest(out)
    with pytest.raises(InputError, match=r"a\.db: run 1: is already in .*out\.db as run 1"):
        merge_memories(out, [b, a])  # b alone would merge: all or nothing
    assert digest(out) == same
    with pytest.raises(InputError, match="is already in"):
        merge_memories(tmp_path / "new.db", [a, a])
    assert not (tmp_path / "new.db").exists()
    # through a chain of merges, by original id + provenance
    merge_memories(tmp_path / "chain.db", [b, out])  # a's run becomes run 2 there
    with pytest.raises(InputError, match=r"a\.db: run 1: is already in .*chain\.db as run 2"):
        merge_memories(tmp_path / "chain.db", [a])
    assert not list(tmp_path.glob(".*.merging"))  # no temporary file left behind


def test_the_same_options_run_again_are_two_runs(tmp_path):
    """Identity includes the start time: two executions of one config are both kept."""
    a = make_memory(tmp_path / "a.db")
    again = make_memory(tmp_path / "again.db")
    with EpisodicMemory(a, read_only=True) as m1, EpisodicMemory(again, read_only=True) as m2:
        assert m1.runs()[0].config == m2.runs()[0].config
    assert merge_memories(tmp_path / "out.db", [a, again]).total_runs == 2


def test_a_failure_mid_merge_leaves_out_as_it_was(tmp_path, monkeypatch):
    out = make_memory(tmp_path / "out.db", scene="first")
    same = digest(out)
    add = merge_module._add
    calls = []

    def crash_on_second(db, path, seen):
        calls.append(path)
        if len(calls) == 2:
            raise OSError("disk full")
        return add(db, path, seen)

    monkeypatch.setattr(merge_module, "_add", crash_on_second)
    with pytest.raises(OSError, match="disk full"):
        merge_memories(out, [make_memory(tmp_path / "b.db", scene="b"),
                             make_memory(tmp_path / "c.db", scene="c")])
    assert digest(out) == same and len(calls) == 2
    assert sorted(p.name for p in tmp_path.iterdir() if "merging" in p.name) == []


def test_a_wal_left_by_a_killed_writer_is_folded_in_first(tmp_path):
    out = make_memory(tmp_path / "out.db", scene="first")
    # a writer that never closed: its last transaction lives only in out.db-wal
    db = sqlite3.connect(out, isolation_level=None)
    db.execute("PRAGMA journal_mode=WAL")
    db.execute("PRAGMA wal_autocheckpoint=0")
    db.execute("UPDATE runs SET scene='in-the-wal'")
    wal = Path(str(out) + "-wal")
    assert wal.stat().st_size > 0
    copy = tmp_path / "copy"
    copy.mkdir()
    for suffix in ("", "-wal"):  # what a killed writer leaves: the file and its WAL
        (copy / f"out.db{suffix}").write_bytes(Path(str(out) + suffix).read_bytes())
    db.close()
    merge_memories(copy / "out.db", [make_memory(tmp_path / "b.db", scene="b")])
    assert [r[0][5] for r in content(copy / "out.db")] == ["in-the-wal", "b"]


def test_inputs_that_are_not_memories_are_refused_with_one_line(tmp_path):
    bad = tmp_path / "bad.db"
    bad.write_bytes(b"not sqlite at all, not even close" * 10)
    with pytest.raises(InputError, match=r"bad\.db: file: is not an ega memory"):
        merge_memories(tmp_path / "out.db", [bad])
    with pytest.raises(InputError, match=r"missing\.db: file: does not exist"):
        merge_memories(tmp_path / "out.db", [tmp_path / "missing.db"])
    out = make_memory(tmp_path / "out.db")
    with pytest.raises(InputError, match="is the output"):
        merge_memories(out, [out])
    assert not (tmp_path / "bad.db-wal").exists()


def test_the_cli_merges_and_refuses_with_exit_2(tmp_path):
    a = make_memory(tmp_path / "a.db")
    b = make_memory(tmp_path / "b.db", scene="b")
    out = tmp_path / "out.db"
    res = CliRunner().invoke(cli, ["memory", "merge", str(out), str(a), str(b)])
    assert res.exit_code == 0, res.output
    assert res.output.splitlines() == [
        f"{a}: run 1", f"{b}: run 2 (was run 1)",
        f"merged 2 run(s), 2 capture(s), 4 attempt(s) from 2 file(s) into {out} (2 run(s) now)"]
    res = CliRunner().invoke(cli, ["memory", "merge", str(out), str(b), "--json"])
    assert res.exit_code == 2
    assert len(res.output.strip().splitlines()) == 1 and "is already in" in res.output
    res = CliRunner().invoke(cli, ["memory", "merge", str(tmp_path / "j.db"), str(b), "--json"])
    assert res.exit_code == 0 and json.loads(res.output)["runs"][0]["id"] == 1


def test_identity_ignores_the_origin_record():
    row = {"id": 4, "started": 1.5, "embodiment": "e", "backend": "b", "ranker": "r",
           "scene": "s", "seed": 0, "attempt_budget": 3, "config": json.dumps({"x": 1})}
    moved = {**row, "id": 9, "config": json.dumps({"x": 1, "origin": {"run_id": 4,
                                                                      "file": "f.db"}})}
    assert run_identity(row) == run_identity(moved)
    assert run_identity(row) != run_identity({**row, "started": 1.6})
    assert run_identity(row) != run_identity({**row, "config": json.dumps({"x": 2})})


def test_docs_memory_md_shows_what_merge_prints(tmp_path, monkeypatch):
    """The block of docs/memory.md's merge section: its commands, run on two one-run memories,
    print its lines."""
    import re
    import shlex

    page = (Path(__file__).resolve().parents[2] / "docs" / "memory.md").read_text()
    section = page[page.index("## Merging memories"):]
    block = re.search(r"```\n(.*?)```", section, flags=re.S).group(1).splitlines()
    monkeypatch.chdir(tmp_path)
    make_memory(Path("a.db"))
    make_memory(Path("b.db"), scene="other")
    printed = []
    for line in block:
        if line.startswith("$ "):
            res = CliRunner().invoke(cli, shlex.split(line[2:])[1:])
            printed.append(line)
            printed += res.output.splitlines()
    assert printed == block
