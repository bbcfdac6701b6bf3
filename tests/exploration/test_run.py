"""`ega run` end to end (oracle backend, few attempts): memory, determinism, resume, recovery."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from ega.behaviour.exploration import Exploration, RunConfig
from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli

EMBODIMENT = "rx60_parallel"


def config(tmp_path, **kw) -> RunConfig:
    base = dict(embodiment=EMBODIMENT, backend="oracle", attempts=3, seed=1,
                memory=str(tmp_path / "m.db"))
    return RunConfig(**{**base, **kw})


def attempts_of(path) -> list[tuple]:
    with EpisodicMemory(path) as memory:
        return [(r["seq"], r["label"], r["ega"], r["tcp"]) for r in memory.attempts()]


def test_short_run_fills_the_memory_and_counts_add_up(tmp_path):
    summary = Exploration(config(tmp_path)).run()
    assert summary.attempts == 3 and sum(summary.outcomes.values()) == 3
    assert sum(sum(v.values()) for v in summary.by_ega.values()) == 3
    with EpisodicMemory(tmp_path / "m.db") as memory:
        [run] = memory.runs()
        assert run.attempts == 3 and run.finished and run.captures == summary.captures
        rows = memory.db.execute("SELECT filter_counts, counts FROM captures").fetchall()
        for filter_counts, counts in rows:
            f, c = json.loads(filter_counts), json.loads(counts)
            verdicts = sum(v for k, v in f.items() if k != "hypotheses")
            assert verdicts == f["hypotheses"] == c["hypotheses"]  # the funnel adds up
        n_hyp = memory.db.execute("SELECT COUNT(*) FROM hypotheses").fetchone()[0]
        assert n_hyp == summary.hypotheses
        labels = {r["label"] for r in memory.attempts()}
        assert labels <= {"successful", "unstable", "unsuccessful", "collision", "aborted"}


def test_same_seed_same_run(tmp_path):
    # separate processes: OMPL's random generator can be seeded once per process only
    for name in ("a", "b"):
        subprocess.run([sys.executable, "-m", "ega.cli", "run", "--embodiment", EMBODIMENT,
                        "--backend", "oracle", "--attempts", "3", "--seed", "1", "--memory",
                        str(tmp_path / f"{name}.db")], check=True, capture_output=True)
    a, b = attempts_of(tmp_path / "a.db"), attempts_of(tmp_path / "b.db")
    assert len(a) == 3 and a == b


def test_run_cli_json(tmp_path):
    result = CliRunner().invoke(cli, ["run", "--embodiment", EMBODIMENT, "--backend", "oracle",
                                      "--attempts", "2", "--memory", str(tmp_path / "m.db"),
                                      "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["format"] == "ega.run/1" and data["attempts"] == 2
    assert set(data["outcomes"]) == {"successful", "unstable", "collision", "unsuccessful",
                                     "aborted"}
    assert set(data["seconds"]) == {"total", "capture", "perception", "hypotheses", "filtering",
                                    "execution", "to_grasp_median"}
    # the images to the chosen grasp: one capture's share of the stages it spans
    sec = data["seconds"]
    assert 0 < sec["to_grasp_median"] <= \
        sec["perception"] + sec["hypotheses"] + sec["filtering"] + 1e-6
    assert data["placed"] and set(data["left"]) <= set(data["placed"])
    assert data["objects"] >= 1 and data["hypotheses"] > 0
    assert data["backend"] == "oracle" and data["planning_world"] == "surfaces"
    # the last capture's filter funnel, in one line, in filter order
    assert data["funnel"].startswith(f"{data['funnel'].split()[0]} hypotheses")
    assert data["funnel"].endswith("accepted") and "\n" not in data["funnel"]
    assert "appending" not in result.stderr  # a new file
    again = CliRunner().invoke(cli, ["run", "--embodiment", EMBODIMENT, "--backend", "oracle",
                                     "--attempts", "1", "--memory", str(tmp_path / "m.db"),
                                     "--json"])
    assert again.exit_code == 0, again.output
    assert f"appending a new run to {tmp_path / 'm.db'}, which holds 1 run" in again.stderr
    assert json.loads(again.stdout)["run_id"] == data["run_id"] + 1


def test_unknown_embodiment_is_one_line(tmp_path):
    result = CliRunner().invoke(cli, ["run", "--embodiment", "nobot", "--memory",
                                      str(tmp_path / "m.db")])
    assert result.exit_code == 2 and "unknown embodiment 'nobot'; valid:" in result.stderr


def test_kill_and_resume_loses_and_duplicates_nothing(tmp_path):
    path = tmp_path / "m.db"
    args = [sys.executable, "-m", "ega.cli", "run", "--embodiment", EMBODIMENT, "--backend",
            "oracle", "--attempts", "6", "--seed", "1", "--memory", str(path)]
    child = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             env={**os.environ})
    deadline = time.time() + 120
    seen = 0
    while seen < 2 and time.time() < deadline:
        line = child.stderr.readline()
        if line.startswith("attempt"):
            seen = int(line.split()[1].split("/")[0])
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    db = sqlite3.connect(path)
    before = db.execute("SELECT COUNT(*) FROM attempts").fetchone()[0]
    db.close()
    assert 2 <= before < 6
    done = subprocess.run([*args, "--resume", "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    total = json.loads(done.stdout)["attempts"]
    rows = attempts_of(path)
    assert before <= total <= 6 and len(rows) == total
    assert [r[0] for r in rows] == list(range(total))  # no gap, no duplicate
    with EpisodicMemory(path) as memory:
        [run] = memory.runs()
        assert run.finished and run.attempts == total
    # what was stored before the kill is exactly what an uninterrupted run does
    whole = tmp_path / "whole.db"
    subprocess.run([*args[:-1], str(whole)], check=True, capture_output=True)
    assert attempts_of(whole)[:before] == rows[:before]


@pytest.mark.slow
def test_kill_minus_9_in_a_loop_then_resume_equals_an_uninterrupted_run(tmp_path):
    """The long version of the test above: killed at three random moments (during perception,
    filtering, execution or a commit), resumed each time; nothing recorded is lost or doubled,
    and the attempts before the first kill are those of a run never interrupted (CI runs the
    one-kill version)."""
    import random

    rng = random.Random(5)
    path = tmp_path / "m.db"
    args = [sys.executable, "-m", "ega.cli", "run", "--embodiment", EMBODIMENT, "--backend",
            "oracle", "--attempts", "8", "--seed", "2", "--memory", str(path)]
    stored: list[list[tuple]] = []
    for _ in range(3):
        resume = ["--resume"] if path.exists() else []
        child = subprocess.Popen(args + resume, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(4.0, 14.0))
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        if path.exists():
            db = sqlite3.connect(path)
            assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
            db.close()
            stored.append(attempts_of(path))
    done = subprocess.run([*args, "--resume", "--json"] if path.exists() else args,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = attempts_of(path)
    assert [r[0] for r in rows] == list(range(len(rows))) and len(rows) <= 8
    for before in stored:  # what each kill left is kept, unchanged
        assert rows[:len(before)] == before
    whole = tmp_path / "whole.db"
    subprocess.run([*args[:-1], str(whole)], check=True, capture_output=True)
    first = len(stored[0]) if stored else 0
    assert attempts_of(whole)[:first] == rows[:first]


def test_resume_without_an_unfinished_run_is_an_error(tmp_path):
    Exploration(config(tmp_path, attempts=1)).run()
    from ega.errors import EgaError

    with pytest.raises(EgaError, match="no unfinished run"):
        Exploration(config(tmp_path, attempts=1), resume=True).run()


def test_resume_refuses_a_scene_file_whose_objects_changed(tmp_path, monkeypatch):
    from ega.errors import EgaError
    from ega.execution import executor as ex

    scene = tmp_path / "scene.toml"
    objects = [("box_small", 0.42, 0.0), ("block", 0.38, -0.12), ("can", 0.38, 0.12)]
    scene.write_text("".join(f'[[object]]\nlibrary = "{n}"\nposition = [{x}, {y}, 0.0]\n'
                             for n, x, y in objects))
    real = ex.GraspExecutor.execute

    def stop_after_one(self, *a, **k):  # the process dies after its first attempt
        result = real(self, *a, **k)
        monkeypatch.setattr(ex.GraspExecutor, "execute", interrupted)
        return result

    def interrupted(self, *a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(ex.GraspExecutor, "execute", stop_after_one)
    with pytest.raises(KeyboardInterrupt):
        Exploration(config(tmp_path, scene=str(scene))).run()
    monkeypatch.setattr(ex.GraspExecutor, "execute", real)
    scene.write_text(scene.read_text().replace('"can"', '"cup"'))
    with pytest.raises(EgaError, match="began in another world"):
        Exploration(config(tmp_path, scene=str(scene)), resume=True).run()
    with EpisodicMemory(tmp_path / "m.db", read_only=True) as memory:
        [run] = memory.runs()
        assert not run.finished and run.attempts == 1  # nothing mixed in


def test_a_ranker_that_breaks_its_contract_ends_the_run_in_one_line(tmp_path):
    from ega import hookimpl
    from ega.errors import EgaError
    from ega.plugins.manager import get_plugin_manager
    from ega.specs import RankerSpec

    class OneScore:
        def score(self, grasps, context):
            return [1.0]  # one score, whatever the number of grasps

    class Plugin:
        @hookimpl
        def ega_register_rankers(self, register):
            register.add(RankerSpec("one-score", "one score for all", lambda arg: OneScore()))

    manager = get_plugin_manager()
    manager.add_plugin(Plugin(), "one-score-plugin")
    manager.__dict__.pop("rankers", None)
    try:
        with pytest.raises(EgaError, match=r"ranker 'one-score' returned \(1,\) scores for \d+"):
            Exploration(config(tmp_path, ranker="one-score", attempts=1)).run()
    finally:
        manager.remove_plugin("one-score-plugin")
    with EpisodicMemory(tmp_path / "m.db", read_only=True) as memory:
        [run] = memory.runs()
        assert run.finished and run.attempts == 0  # closed, not left to resume


def test_a_diverging_attempt_does_not_end_the_run(tmp_path, monkeypatch):
    from ega.execution import executor as ex
    from ega.execution.motion import Diverged

    calls = {"n": 0}
    original = ex.GraspExecutor._attempt

    def flaky(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 1:
            raise Diverged("injected NaN in qacc")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(ex.GraspExecutor, "_attempt", flaky)
    summary = Exploration(config(tmp_path, attempts=2)).run()
    assert summary.attempts == 2 and summary.outcomes.get("aborted", 0) >= 1
    reasons = [r["reason"] for r in EpisodicMemory(tmp_path / "m.db").attempts()]
    assert "diverged" in reasons[0]


def test_planner_timeouts_and_no_ik_are_counted_not_fatal(tmp_path, monkeypatch):
    from ega.robot import filters
    from ega.robot.planning import PlanResult

    monkeypatch.setattr(filters, "plan_path",
                        lambda *a, **k: PlanResult(None, 0.0, "no path within 0.00 s"))
    summary = Exploration(config(tmp_path, attempts=2)).run()
    assert summary.attempts == 0 and "nothing left to try" in summary.stop_reason
    with EpisodicMemory(tmp_path / "m.db") as memory:
        f = json.loads(memory.db.execute("SELECT filter_counts FROM captures").fetchone()[0])
    assert f["no_path"] >= 1 and f["accepted"] == 0


def test_verbose_run_logs_each_capture_and_attempt_and_quiet_shows_none(tmp_path):
    args = ["run", "--embodiment", EMBODIMENT, "--backend", "oracle", "--attempts", "1"]
    loud = CliRunner().invoke(cli, ["-v", *args, "--memory", str(tmp_path / "v.db")])
    assert loud.exit_code == 0, loud.output
    assert "ega: INFO: capture 1: " in loud.stderr and "hypotheses" in loud.stderr
    assert "ega: INFO: attempt 1: EGA " in loud.stderr and "ega: INFO: run ends: " in loud.stderr
    quiet = CliRunner().invoke(cli, ["-q", *args, "--memory", str(tmp_path / "q.db")])
    assert quiet.exit_code == 0, quiet.output
    assert "ega: INFO" not in quiet.stderr and "ega: WARNING" not in quiet.stderr
    default = CliRunner().invoke(cli, [*args, "--memory", str(tmp_path / "d.db")])
    assert "ega: INFO" not in default.stderr
