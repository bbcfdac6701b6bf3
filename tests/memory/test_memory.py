"""The episodic memory: schema, round trip, statistics, CSV export, durability under kill -9."""

from __future__ import annotations

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from ega.behaviour.memory import EpisodicMemory
from ega.errors import InputError
from ega.geometry.hypotheses import generate
from ega.geometry.params import EgaParams
from ega.geometry.synthetic import box_top
from ega.learning.features import grasp_features

RUN = dict(embodiment="bot", backend="oracle", ranker="verticality", scene="default", seed=3,
           attempt_budget=10, config={"attempts": 10}, versions={"ega": "test"})


def stored_capture(memory: EpisodicMemory, run: int) -> tuple[int, list[int]]:
    prims = box_top()
    grasps = generate(prims, ega_params=EgaParams(parents="middle", encompass_tilts=())  # 12
                      ).oppositions
    feats = grasp_features(grasps, prims.camera_position, [0, 0, -1])
    return memory.add_capture(
        run, camera={"position": prims.camera_position}, counts={"primitives": len(prims)},
        filter_counts={"accepted": 1}, timings={"perceive": 0.1}, grasps=grasps,
        scores=-grasps.approach[:, 2], features=feats, verdicts=["accepted"] * len(grasps))


def test_round_trip_and_stats(tmp_path):
    path = tmp_path / "m.db"
    with EpisodicMemory(path) as memory:
        run = memory.start_run(**RUN)
        _, ids = stored_capture(memory, run)
        assert len(ids) == 12 and len(set(ids)) == 12
        memory.record_attempt(run, ids[0], label="successful", reason="", truth={
            "lifted": True, "object": "box"}, sensing={"aperture": 0.04}, timings={"close": 1})
        memory.record_attempt(run, ids[1], label="unsuccessful", reason="", truth={
            "lifted": False}, sensing={}, timings={})
        memory.finish_run(run)
    with EpisodicMemory(path) as memory:
        [info] = memory.runs()
        assert info.attempts == 2 and info.captures == 1 and info.finished
        rows = memory.attempts(run)
        assert [r["label"] for r in rows] == ["successful", "unsuccessful"]
        assert rows[0]["ega"] == 1 and rows[0]["height"] == pytest.approx(0.1)
        stats = memory.stats()["runs"][0]
        assert stats["labels"]["successful"] == 1 and stats["labels"]["unsuccessful"] == 1
        assert stats["truth"]["successful"]["lifted"] == 1


def test_features_are_the_papers(tmp_path):
    prims = box_top(height=0.1, camera=(0.0, 0.0, 1.0))
    grasps = generate(prims, ega_params=EgaParams(parents="middle")).oppositions  # centred
    f = grasp_features(grasps, prims.camera_position, [0, 0, -1])
    ega1 = grasps.ega == 1
    np.testing.assert_allclose(f[ega1, 0], 0.1)            # F1 height of P_TCP
    np.testing.assert_allclose(f[ega1, 1], 0.0, atol=1e-9)  # F2 n_p is vertical
    np.testing.assert_allclose(f[ega1, 2], grasps.parent_distance[ega1])  # F3 d_p
    np.testing.assert_allclose(f[ega1, 3], 0.9)            # F4 camera distance
    np.testing.assert_allclose(f[ega1, 4], 0.0, atol=1e-9)  # F5 on the optical axis


def test_csv_export_has_every_table(tmp_path):
    with EpisodicMemory(tmp_path / "m.db") as memory:
        run = memory.start_run(**RUN)
        _, ids = stored_capture(memory, run)
        memory.record_attempt(run, ids[0], label="collision", reason="wrist force", truth={},
                              sensing={}, timings={})
        files = memory.export_csv(tmp_path / "csv")
    names = sorted(p.name for p in files)
    assert names == ["attempts.csv", "captures.csv", "hypotheses.csv", "runs.csv"]
    with (tmp_path / "csv" / "hypotheses.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == 12


def test_not_a_memory_file_is_a_one_line_error(tmp_path):
    bad = tmp_path / "bad.db"
    bad.write_text("hello, not sqlite" * 100)
    with pytest.raises(InputError, match="bad.db: file: is not an ega memory"):
        EpisodicMemory(bad)


def test_unknown_label_is_refused(tmp_path):
    with EpisodicMemory(tmp_path / "m.db") as memory:
        run = memory.start_run(**RUN)
        _, ids = stored_capture(memory, run)
        with pytest.raises(ValueError, match="valid: successful"):
            memory.record_attempt(run, ids[0], label="great", reason="", truth={}, sensing={},
                                  timings={})


WRITER = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {tests!r})
    from memory.test_memory import RUN, stored_capture
    from ega.behaviour.memory import EpisodicMemory
    memory = EpisodicMemory({path!r})
    run = memory.start_run(**RUN)
    _, ids = stored_capture(memory, run)
    for k in range(10_000):
        memory.record_attempt(run, ids[k % len(ids)], label="successful", reason="",
                              truth={{}}, sensing={{"k": k}}, timings={{}})
        print(k, flush=True)
        time.sleep(0.002)
""")


def test_kill_minus_9_loses_at_most_the_attempt_in_flight(tmp_path):
    path = tmp_path / "m.db"
    tests = os.path.dirname(os.path.dirname(__file__))
    child = subprocess.Popen([sys.executable, "-c", WRITER.format(tests=tests, path=str(path))],
                             stdout=subprocess.PIPE, text=True)
    reported = -1
    deadline = time.time() + 30
    while reported < 40 and time.time() < deadline:
        reported = int(child.stdout.readline())
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    assert reported >= 40
    db = sqlite3.connect(path)
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    stored = db.execute("SELECT COUNT(*) FROM attempts").fetchone()[0]
    db.close()
    assert stored >= reported + 1  # every attempt reported as written is there
    with EpisodicMemory(path) as memory:  # and the file opens for a resume
        assert memory.runs()[0].attempts == stored


def test_memory_cli_stats_and_export(tmp_path):
    import json

    from click.testing import CliRunner

    from ega.cli import cli

    path = tmp_path / "m.db"
    with EpisodicMemory(path) as memory:
        run = memory.start_run(**RUN)
        _, ids = stored_capture(memory, run)
        memory.record_attempt(run, ids[0], label="successful", reason="", truth={
            "lifted": True}, sensing={}, timings={})
    result = CliRunner().invoke(cli, ["memory", "stats", str(path), "--json"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)["runs"][0]["labels"]["successful"] == 1
    text = CliRunner().invoke(cli, ["memory", "stats", str(path)]).stdout
    assert "1/10 attempts" in text and "unfinished" in text
    out = CliRunner().invoke(cli, ["memory", "export", str(path), "--csv", str(tmp_path / "c")])
    assert out.exit_code == 0 and (tmp_path / "c" / "attempts.csv").is_file()
    missing = CliRunner().invoke(cli, ["memory", "stats", str(tmp_path / "nope.db")])
    assert missing.exit_code == 2 and "does not exist" in missing.stderr
