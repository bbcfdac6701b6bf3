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
                                      str(tmp_path), "--backend", "oracle", "--json"])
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
                                      "--workers", "2", "--out", str(tmp_path),
                                      "--backend", "oracle"])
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


def test_an_earlier_bench_is_refused_resumed_or_replaced(serial, tmp_path):
    """Never overwritten or mixed silently: a directory that holds a bench is refused; with
    ``resume`` its finished rounds are kept (a deleted memory's round runs again); with
    ``force`` it is replaced."""
    import shutil

    from ega.errors import InputError

    out, doc = serial
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    jobs = plan_rounds("single", embodiment="rx60_parallel", rounds=1, attempts=2,
                       objects=OBJECTS, out=copy)
    before = stored(copy)
    with pytest.raises(InputError, match=r"holds an earlier bench \(2 memories\); pass "
                                         "--resume"):
        run_bench(jobs, out=copy)
    assert stored(copy) == before  # nothing touched
    kept = run_bench(jobs, out=copy, on_existing="resume")
    assert kept["resumed"] == len(OBJECTS) and stored(copy) == before
    assert kept["variants"] == doc["variants"]
    Path(jobs[1].memory).unlink()
    again = run_bench(jobs, out=copy, on_existing="resume")
    assert again["resumed"] == 1 and stored(copy) == before  # the same round, run again
    assert again["variants"]["ega+verticality"]["attempts"] == \
        doc["variants"]["ega+verticality"]["attempts"]
    (copy / "single" / "stray.db").write_bytes(b"")
    replaced = run_bench(jobs[:1], out=copy, on_existing="force")
    assert replaced["resumed"] == 0 and len(list((copy / "single").rglob("*.db"))) == 1


def test_the_command_refuses_and_resumes(serial, tmp_path):
    import shutil

    out, _ = serial
    shutil.copytree(out, tmp_path / "b")
    args = ["bench", "single", "--embodiment", "rx60_parallel", "--objects", ",".join(OBJECTS),
            "--rounds", "1", "--attempts", "2", "--out", str(tmp_path / "b"), "--backend", "oracle"]
    refused = CliRunner().invoke(cli, args)
    assert refused.exit_code == 2 and "--resume" in refused.output
    both = CliRunner().invoke(cli, [*args, "--resume", "--force"])
    assert both.exit_code == 2 and "exclude each other" in both.output
    resumed = CliRunner().invoke(cli, [*args, "--resume"])
    assert resumed.exit_code == 0, resumed.output
    assert "resumed: 2 of 2 rounds kept" in resumed.output
