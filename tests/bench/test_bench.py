"""`ega bench` end to end: a tiny single-object bench, serial = parallel, merged metrics."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.bench import metrics, plan_rounds, run_bench
from ega.cli import cli

OBJECTS = ["box_small", "cup"]


def stored(directory: Path) -> list[tuple]:
    """Every memory's attempts and capture counts, in file order (no timings)."""
    out = []
    for f in sorted(directory.rglob("*.db")):
        db = sqlite3.connect(f)
        attempts = db.execute("SELECT a.seq, a.label, a.truth, h.ega, h.tcp FROM attempts a "
                              "JOIN hypotheses h ON h.id = a.hypothesis_id ORDER BY a.id"
                              ).fetchall()
        captures = db.execute("SELECT counts, filter_counts FROM captures ORDER BY id").fetchall()
        db.close()
        out.append((f.name, attempts, captures))
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    jobs = plan_rounds("single", embodiment="rx60_parallel", rounds=1, attempts=2,
                       objects=OBJECTS, out=out)
    return out, run_bench(jobs, workers=1, out=out)


def test_bench_merges_the_rounds(serial):
    out, doc = serial
    assert doc["format"] == "ega.bench/1" and len(doc["rounds"]) == len(OBJECTS)
    m = doc["variants"]["ega+verticality"]
    assert m == metrics(doc["rounds"])
    assert m["errors"] == 0 and m["placed"] == len(OBJECTS)
    assert 0 < m["attempts"] <= 2 * len(OBJECTS)
    assert sum(m["outcomes"].values()) == m["attempts"]
    assert m["gsr"] == m["lifted"] / m["attempts"] and m["dr"] == m["removed"] / m["placed"]
    assert json.loads((out / "single" / "bench.json").read_text())["variants"] == doc["variants"]
    assert len(list((out / "single").rglob("*.db"))) == len(OBJECTS)
    for r in doc["rounds"]:  # one object per round: left unless it reached the drop zone
        assert r["placed"] == [r["scene"].split(":")[1].split("@")[0]]
        assert len(r["left"]) == r["objects"] - r["removed"]
    assert set(m["coverage"]) == set(OBJECTS)


def test_two_workers_give_the_serial_result(serial, tmp_path):
    out, doc = serial
    result = CliRunner().invoke(cli, ["bench", "single", "--embodiment", "rx60_parallel",
                                      "--objects", ",".join(OBJECTS), "--rounds", "1",
                                      "--attempts", "2", "--workers", "2", "--out",
                                      str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    parallel = json.loads(result.stdout)
    assert stored(tmp_path) == stored(out)
    for key in ("attempts", "outcomes", "lifted", "removed", "placed", "gsr", "dr"):
        assert parallel["variants"]["ega+verticality"][key] == \
            doc["variants"]["ega+verticality"][key]


def test_report_reads_a_bench_directory(serial):
    out, doc = serial
    result = CliRunner().invoke(cli, ["report", str(out / "single"), "--json"])
    assert result.exit_code == 0, result.output
    rep = json.loads(result.stdout)
    assert rep["totals"]["rx60_parallel"]["attempts"] == doc["variants"]["ega+verticality"][
        "attempts"]
    assert set(rep["outcomes_by_object"]["rx60_parallel"]) <= set(OBJECTS)


def test_unknown_embodiment_fails_before_spawning(tmp_path):
    result = CliRunner().invoke(cli, ["bench", "pile", "--embodiment", "nobot", "--out",
                                      str(tmp_path)])
    assert result.exit_code == 2 and "unknown embodiment 'nobot'; valid:" in result.stderr


def test_compare_on_a_pile_round(tmp_path):
    result = CliRunner().invoke(cli, ["bench", "pile", "--embodiment", "rx60_parallel",
                                      "--rounds", "1", "--attempts", "2", "--compare",
                                      "--workers", "2", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for variant in ("ega+verticality", "ega+random", "antipodal", "paper"):
        assert variant in result.stdout
    assert len(list((tmp_path / "pile").rglob("*.db"))) == 4
    assert "GSR [95% CI]" in result.stdout


def test_wilson_interval_matches_the_closed_form():
    from ega.bench.runner import wilson

    lo, hi = wilson(8, 10)
    assert abs(lo - 0.4902) < 1e-3 and abs(hi - 0.9433) < 1e-3
    assert wilson(0, 20)[0] == 0.0 and 0.15 < wilson(0, 20)[1] < 0.17
    assert wilson(0, 0) == (0.0, 1.0)


def test_a_failed_round_is_counted_apart_not_as_a_round_that_ran():
    from ega.bench.runner import metrics

    ran = {"attempts": 4, "outcomes": {"successful": 3, "collision": 1}, "objects": 8,
           "removed": 3, "truth": {"lifted": 3}, "seconds": {"total": 10.0}, "placed": [],
           "left": {}}
    failed = {"error": "InputError: complex-5:47000: scene: …", "attempts": 0,
              "outcomes": {}, "objects": 0, "removed": 0, "truth": {"lifted": 0},
              "seconds": {"total": 0.0}}
    m = metrics([ran, failed, ran])
    assert m["rounds"] == 2 and m["errors"] == 1
    assert m["attempts"] == 8 and m["placed"] == 16 and m["dr"] == 6 / 16
