"""Campaigns (``ega campaign CAMPAIGN.toml``): a tiny grid end to end, resumed after a rerun, a
lost summary and a Ctrl-C; its cells are the benches ``ega bench`` writes; bad files fail in one
line before anything runs; ``ega report`` on the directory; Ray gives the local rounds."""

from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.bench.campaign import load, plan, read_document, run_campaign
from ega.cli import cli
from ega.cli.campaign_cmd import campaign_tables
from ega.outcome import LABELS
from tests.bench.test_curve import FakeExecutor

TINY = """\
[campaign]
out = "{out}"
workers = 2

[[bench]]
protocol = "single"
embodiment = "rx60_parallel"
backend = "oracle"
seed = [0, 1]
objects = ["box_small"]
rounds = 2
attempts = 1
"""
"""Two cells (seeds 0 and 1) of two rounds, one attempt each (oracle): four rounds."""
CELLS = ("single/rx60_parallel-oracle-s0", "single/rx60_parallel-oracle-s1")


def write(tmp: Path, out: str = "out", text: str = TINY) -> Path:
    path = tmp / "tiny.toml"
    path.write_text(text.format(out=out), encoding="utf-8")
    return path


def campaign(*args: str):
    return CliRunner().invoke(cli, ["campaign", *args])


def progress_lines(stderr: str) -> list[str]:
    """The progress lines: one per round that ran in this run."""
    return [line for line in stderr.splitlines() if line.startswith("[") and " ETA " in line]


def memories(out: Path) -> dict[str, float]:
    """Every round memory under ``out`` with its modification time."""
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in sorted(out.rglob("*.db"))}


def per_round(doc: dict) -> list[dict]:
    """A bench's rounds without their timings and memory paths."""
    return [{k: v for k, v in r.items() if k not in ("seconds", "memory")} for r in doc["rounds"]]


def runs(memory: Path) -> int:
    db = sqlite3.connect(memory)
    try:
        return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    finally:
        db.close()


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """The tiny campaign, run once: (its directory, the command's result)."""
    tmp = tmp_path_factory.mktemp("campaign")
    res = campaign(str(write(tmp, str(tmp / "out"))))
    assert res.exit_code == 0, res.output
    return tmp / "out", res


def test_a_tiny_campaign_runs_every_cell_into_its_bench(done):
    out, res = done
    assert len(progress_lines(res.stderr)) == 4
    assert "[4/4] 100% ETA 0s" in res.stderr
    doc = json.loads((out / "campaign.json").read_text())
    assert doc["format"] == "ega.campaign/1" and doc["finished"] and doc["total"] == 4
    assert doc["text"] == TINY.format(out=out)  # the file the campaign ran
    assert [c["name"] for c in doc["cells"]] == list(CELLS)
    assert len(doc["plan"]) == 4 and {r["memory"].split("/")[1] for r in doc["plan"]} == {
        "rx60_parallel-oracle-s0", "rx60_parallel-oracle-s1"}
    for name, seed in zip(CELLS, (0, 1), strict=True):
        bench = json.loads((out / name / "bench.json").read_text())
        assert bench["format"] == "ega.bench/1" and bench["protocol"] == "single"
        assert [r["round"] for r in bench["rounds"]] == [0, 1]  # the cell's own numbering
        assert [r["seed"] for r in bench["rounds"]] == [1000 * seed, 1000 * seed + 1]
        assert all(Path(r["memory"]).parent == out / name / "ega+verticality"
                   and Path(r["memory"]).is_file() and r["attempts"] == 1
                   for r in bench["rounds"])
        cell = next(c for c in doc["cells"] if c["name"] == name)
        assert cell["metrics"] == bench["variants"]
    table = res.stdout.splitlines()
    assert "single: 2 cell(s)" in table
    rows = [line for line in table if line.startswith("rx60_parallel-oracle-s")]
    assert len(rows) == 2 and all("ega+verticality" in r for r in rows)


def test_a_cell_is_the_bench_ega_bench_writes(done, tmp_path):
    out, _ = done
    res = CliRunner().invoke(cli, ["bench", "single", "--embodiment", "rx60_parallel",
                                   "--backend", "oracle", "--objects", "box_small", "--rounds",
                                   "2", "--attempts", "1", "--seed", "1", "--workers", "2",
                                   "--out", str(tmp_path), "--json"])
    assert res.exit_code == 0, res.output
    bench = json.loads(res.stdout)
    cell = json.loads((out / CELLS[1] / "bench.json").read_text())
    assert per_round(cell) == per_round(bench)
    assert set(cell) == set(bench) - {"file"}
    for key in ("protocol", "embodiment", "backend", "free_gripper", "look", "executor"):
        assert cell[key] == bench[key]
    strip = ("seconds", "attempts_per_min")
    assert {v: {k: x for k, x in m.items() if k not in strip} for v, m in
            cell["variants"].items()} == {v: {k: x for k, x in m.items() if k not in strip}
                                          for v, m in bench["variants"].items()}
    assert [Path(r["memory"]).relative_to(out / CELLS[1]) for r in cell["rounds"]] == [
        Path(r["memory"]).relative_to(tmp_path / "single") for r in bench["rounds"]]


def test_a_rerun_keeps_every_round(done, tmp_path):
    out, first = done
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    before = memories(copy)
    res = campaign(str(write(tmp_path, str(copy))))
    assert res.exit_code == 0, res.output
    assert "4 rounds (4 done)" in res.stderr and progress_lines(res.stderr) == []
    assert memories(copy) == before  # not one memory written again
    assert "4 round(s) kept from earlier" in res.stdout
    again = json.loads((copy / CELLS[0] / "bench.json").read_text())
    assert per_round(again) == per_round(json.loads((out / CELLS[0] / "bench.json").read_text()))


def test_a_lost_summary_reruns_its_round_only(done, tmp_path):
    out, _ = done
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    before = memories(copy)
    lost = sorted((copy / CELLS[1]).rglob("*.summary.json"))[1]
    lost.unlink()
    dry = campaign(str(write(tmp_path, str(copy))), "--dry-run")
    assert dry.exit_code == 0 and "4 rounds (3 done)" in dry.stdout
    res = campaign(str(write(tmp_path, str(copy))))
    assert res.exit_code == 0, res.output
    ran = progress_lines(res.stderr)
    assert len(ran) == 1 and CELLS[1] in ran[0] and "single:box_small@1" in ran[0]
    after = memories(copy)
    rerun = str(Path(str(lost.relative_to(copy)).removesuffix(".summary.json")))
    assert {k for k in before if after[k] != before[k]} == {rerun}
    assert lost.is_file()
    cell = json.loads((copy / CELLS[1] / "bench.json").read_text())
    assert per_round(cell) == per_round(json.loads((out / CELLS[1] / "bench.json").read_text()))
    assert cell["resumed"] == 1


def as_a_background_job() -> None:
    """Start with SIGINT ignored, as a background job of a non-interactive shell does (how CI
    may run the suite): ega campaign must still stop on Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def test_ctrl_c_then_the_same_command_finishes_every_round_once(done, tmp_path):
    out, _ = done
    path = write(tmp_path, "out")
    command = [sys.executable, "-m", "ega.cli", "campaign", str(path)]
    proc = subprocess.Popen(command, cwd=tmp_path, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MUJOCO_GL": "egl"},
                            preexec_fn=as_a_background_job)
    assert proc.stderr is not None
    seen = []
    for line in proc.stderr:  # the first round landed: interrupt the others mid-way
        seen.append(line)
        if line.startswith("[") and " ETA " in line:
            proc.send_signal(signal.SIGINT)
            break
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 130, "".join(seen) + rest
    message = [line for line in rest.splitlines() if line.startswith("ega: interrupted")]
    assert len(message) == 1 and message[0].endswith(f"ega campaign {path}"), rest
    assert "Traceback" not in rest.split("ega: interrupted")[-1]
    finished = int(message[0].split()[2])
    assert 1 <= finished < 4
    res = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, "MUJOCO_GL": "egl"}, timeout=300)
    assert res.returncode == 0, res.stderr
    assert f"4 rounds ({finished} done)" in res.stderr
    assert len(progress_lines(res.stderr)) == 4 - finished
    for name in CELLS:
        cell = json.loads((tmp_path / "out" / name / "bench.json").read_text())
        assert all(runs(tmp_path / r["memory"]) == 1 for r in cell["rounds"])
        assert per_round(cell) == per_round(json.loads((out / name / "bench.json").read_text()))


@pytest.mark.parametrize(("text", "message"), [
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "sed = 1\n", "bench[1]: sed: not a key of a grid entry; valid: protocol,"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "[[bench]]\nprotocol = ['pile', 'packed']\nembodiment = ['rx60_parallel', 'nobody']\n"
     "backend = 'oracle'\n", "bench[2]: embodiment: unknown embodiment 'nobody'; valid:"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'sonar'\n",
     "bench[1]: backend: unknown vision backend 'sonar'; valid:"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "variant = ['antipodal', 'best']\n",
     "bench[1]: variant: expected one of ega+verticality, ega+random, antipodal, paper, got "
     "'best'"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "rounds = 0\n", "bench[1]: rounds: expected an integer >= 1, got 0"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "objects = ['box_small']\n", "bench[1]: objects: applies to protocol = \"single\" only"),
    ("[[bench]]\nprotocol = 'learning-curve'\nembodiment = 'rx60_parallel'\n"
     "backend = 'oracle'\nsizes = []\nrounds = 3\nheld-out = 1\n",
     "bench[1]: sizes: expected a list of training attempts like [100, 300], got []"),
    ("[[bench]]\nprotocol = 'learning-curve'\nembodiment = 'rx60_parallel'\n"
     "backend = 'oracle'\nsizes = [10]\nrounds = 3\n",
     "bench[1]: held-out: missing"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "[[bench]]\nprotocol = 'pile'\nembodiment = 'rx60_parallel'\nbackend = 'oracle'\n"
     "attempts = 3\n", "bench[2]: writes "),
    ("[campaign]\nworkers = 'two'\n[[bench]]\nprotocol = 'pile'\n"
     "embodiment = 'rx60_parallel'\nbackend = 'oracle'\n",
     "campaign: workers: expected an integer >= 1, got 'two'"),
    ("[campaign]\naddress = 'localhost:6379'\n[[bench]]\nprotocol = 'pile'\n"
     "embodiment = 'rx60_parallel'\nbackend = 'oracle'\n",
     "campaign: address: applies to executor = \"ray\" only"),
    ("[camp]\nout = 'x'\n", "camp: not a campaign key"),
    ("[[bench]]\nprotocol = 'pile'\nembodiment = \n", "TOML: "),
])
def test_a_bad_campaign_file_is_one_line_naming_the_entry_and_key(tmp_path, monkeypatch, text,
                                                                  message):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    res = campaign(str(path))
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ega: error: {path}: "), res.stderr
    assert message in lines[0], lines[0]
    assert not (tmp_path / "ega-campaign").exists()  # nothing ran, nothing was written


def test_a_changed_round_is_refused_not_mixed(done, tmp_path):
    out, _ = done
    changed = TINY.replace("attempts = 1", "attempts = 2")
    res = campaign(str(write(tmp_path, str(out), changed)), "--dry-run")
    assert res.exit_code == 2
    assert f"bench[1]: {out}/campaign.json ran single/rx60_parallel-oracle-s0/ega+verticality/" \
           "round-000-single-box_small-0.db with attempts = 1, this file asks for 2" \
           in res.stderr


def test_an_added_entry_keeps_the_finished_rounds_of_the_others(done, tmp_path):
    out, _ = done
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    first = TINY.split("[[bench]]")[1]
    more = TINY.replace("[[bench]]", "[[bench]]\nprotocol = 'pile'\nembodiment = "
                        "'rx60_parallel'\nbackend = 'oracle'\nname = 'more'\nrounds = 1\n\n"
                        "[[bench]]", 1)
    assert more.count("[[bench]]") == 2 and first in more
    p = plan(load(write(tmp_path, str(copy), more)))
    assert p.grid[0].index == 0 and p.cells[1][1][0].index == 1  # the old rounds moved
    res = campaign(str(write(tmp_path, str(copy), more)), "--dry-run")
    assert res.exit_code == 0, res.output
    assert "5 rounds (4 done)" in res.stdout
    assert "more/pile/rx60_parallel-oracle-s0" in res.stdout


def test_ega_report_on_the_campaign_prints_one_table_per_protocol(done):
    out, res = done
    report = CliRunner().invoke(cli, ["report", str(out)])
    assert report.exit_code == 0, report.output
    assert report.stdout.strip() == res.stdout.strip()
    assert report.stdout.count("single: 2 cell(s)") == 1
    as_json = CliRunner().invoke(cli, ["report", str(out), "--json"])
    assert json.loads(as_json.stdout)["format"] == "ega.campaign/1"
    assert CliRunner().invoke(cli, ["report", str(out), "--plots", "p"]).exit_code == 2
    cell = CliRunner().invoke(cli, ["report", str(out / CELLS[0])])  # its memories
    assert cell.exit_code == 0 and "2 runs from 2 file(s)" in cell.stdout


def test_the_shipped_campaigns_are_valid():
    root = Path(__file__).resolve().parents[2] / "campaigns"
    curve = load(root / "learning-curve.toml")
    assert not curve.cells and len(curve.curves) == 1
    c = curve.curves[0]
    assert (c.embodiment, c.backend, c.seed, c.sizes, c.rounds, c.held_out, c.attempts) == (
        "rx60_parallel", "oracle", 61, (100, 300, 1000), 230, 20, 6)
    example = plan(load(root / "example.toml"))
    assert {(cell.protocol, cell.seed, cell.variants) for cell, _ in example.cells} == {
        (p, s, ("ega+verticality", "antipodal")) for p in ("pile", "packed") for s in (0, 1)}
    assert all(cell.backend == "oracle" for cell, _ in example.cells)
    for path in sorted(root.glob("*.toml")):  # every shipped file plans
        assert plan(load(path)).rounds, path.name


def test_ray_on_a_local_instance_gives_the_local_rounds(done, tmp_path, monkeypatch):
    pytest.importorskip("ray", reason="the ray extra is not installed")
    out, _ = done
    monkeypatch.chdir(tmp_path)  # a relative out: what a Ray task recreates in its scratch
    t0 = time.perf_counter()
    res = campaign(str(write(tmp_path, "out")), "--executor", "ray")
    assert res.exit_code == 0, res.output
    assert "2 worker(s) on a local Ray instance" in res.stderr
    assert len(progress_lines(res.stderr)) == 4, time.perf_counter() - t0
    for name in CELLS:
        cell = json.loads((tmp_path / "out" / name / "bench.json").read_text())
        assert cell["executor"] == "ray"
        assert per_round(cell) == per_round(json.loads((out / name / "bench.json").read_text()))
        assert all(runs(Path(r["memory"])) == 1 for r in cell["rounds"])


class Fake(FakeExecutor):
    """The learning curve's fake executor (synthetic memories; every outcome counted and the
    memory named, as in a real summary), closable like a real one."""

    def run(self, jobs, progress=None):
        memory = {j.index: j.memory for j in jobs}

        def counted(summary, done, total):
            summary["outcomes"] = {k: summary["outcomes"].get(k, 0) for k in LABELS}
            summary["memory"] = memory[summary["round"]]
            if progress is not None:
                progress(summary, done, total)

        return super().run(jobs, counted)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


CURVE = """\
[campaign]
out = "{out}"

[[bench]]
protocol = "pile"
embodiment = "rx60_parallel"
backend = "oracle"
rounds = 2
attempts = 4

[[bench]]
protocol = "learning-curve"
embodiment = "rx60_parallel"
backend = "oracle"
seed = 4
sizes = [12, 40, 500]
rounds = 5
held-out = 2
attempts = 12
"""


@pytest.mark.filterwarnings("ignore:One of the clusters is empty")
def test_a_learning_curve_entry_runs_through_run_curve_after_the_grid(tmp_path):
    c = load(write(tmp_path, str(tmp_path / "out"), CURVE))
    p = plan(c)
    assert [len(jobs) for _, jobs in p.cells] == [2] and len(p.curves[0][1]) == 5 + 2 * 4
    ex = Fake()
    seen = []
    doc = run_campaign(c, ex, lambda s, where, d, t: seen.append((where, d, t)))
    planned = [j.index for j in p.grid] + [j.index for j in p.curves[0][1]]
    assert ex.ran == planned[:2 + 5 + 2 + 2 * 2]  # the grid, then the curve; size 500: skipped
    assert [d for _, d, _ in seen] == list(range(1, 14))
    assert {w for w, _, _ in seen} == {"pile/rx60_parallel-oracle-s0", "learning-curve"}
    info = doc["curves"][0]
    assert Path(info["curve"]) == tmp_path / "out" / "learning-curve" / "curve.json"
    png = tmp_path / "out" / "learning-curve" / "curve.png"
    assert info["plot"] == str(png) and png.read_bytes()[:4] == b"\x89PNG"
    assert [pt.get("variant") for pt in info["result"]["points"]] == [
        "learned-12", "learned-40", None]
    assert doc["total"] == 13 and doc["finished"]
    text = campaign_tables(read_document(tmp_path / "out"))
    assert "pile: 1 cell(s)" in text and "learning curve on rx60_parallel" in text
    assert "skipped: the 5 training rounds hold 60 attempts, fewer than 500" in text
    assert f"plot: {png}" in text
    again = run_campaign(c, ex, lambda *a: pytest.fail("a finished round ran again"))
    assert again["curves"][0]["result"]["resumed"] == 11
    assert again["resumed"] == 2 + 11  # the grid's and the curve's


@pytest.mark.filterwarnings("ignore:One of the clusters is empty")
def test_ega_bench_learning_curve_prints_the_table_and_writes_the_plot(tmp_path, monkeypatch):
    import ega.bench.executors

    ex = Fake()
    monkeypatch.setattr(ega.bench.executors, "make_executor", lambda *a, **k: ex)
    args = ["bench", "learning", "--embodiment", "rx60_parallel", "--backend", "oracle",
            "--curve", "12,40", "--rounds", "5", "--held-out", "2", "--attempts", "12",
            "--out", str(tmp_path)]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    assert "5 training rounds, 2 held-out rounds per ranker" in res.stderr
    assert "learning curve on rx60_parallel" in res.stdout
    assert len(ex.ran) == 5 + 2 + 2 * 2
    png = tmp_path / "learning-curve" / "curve.png"
    assert f"plot: {png}" in res.stdout and png.read_bytes()[:4] == b"\x89PNG"
    again = CliRunner().invoke(cli, args)
    assert "resumed: 11 rounds kept" in again.stderr and len(ex.ran) == 11
    for bad, message in ((["--curve", "10,x"], "expected training attempts like"),
                         (["--held-out", "3"], "--held-out applies to --curve only"),
                         (["--curve", "10", "--ucb", "0.5"], "--curve resumes by itself")):
        args = ["bench", "learning", "--embodiment", "rx60_parallel", "--out", str(tmp_path)]
        res = CliRunner().invoke(cli, [*args, *bad])
        assert res.exit_code == 2 and message in res.output, res.output
