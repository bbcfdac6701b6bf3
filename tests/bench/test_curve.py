"""The resumable round ledger (``ega.bench.ledger``) and the learning curve (``ega.bench.curve``)
on a fake executor that writes synthetic memories: what is rerun, what is kept, which attempts
each model learns from, and that learned and verticality meet the same held-out scenes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ega.behaviour.memory import EpisodicMemory
from ega.bench.curve import curve_table, prefix_rounds, run_curve, write_plot
from ega.bench.ledger import done, run_resumable, summary_path
from ega.bench.protocols import plan_rounds
from tests.learning.test_learning import filled_memory

pytestmark = pytest.mark.filterwarnings("ignore:One of the clusters is empty")


class FakeExecutor:
    """Runs a round by writing a synthetic memory of ``attempts`` attempts (mixed outcomes);
    ``fail`` names round indices that fail (the first time)."""

    name, workers = "fake", 1

    def __init__(self, fail: set[int] | None = None) -> None:
        self.ran: list[int] = []
        self.fail = set(fail or ())

    def run(self, jobs, progress=None):
        out = []
        for k, job in enumerate(jobs, 1):
            self.ran.append(job.index)
            if job.index in self.fail:
                self.fail.discard(job.index)
                summary = {"round": job.index, "variant": job.variant, "scene": job.scene,
                           "seed": job.seed, "error": "boom", "attempts": 0,
                           "outcomes": {}, "truth": {"lifted": 0}, "objects": 0, "removed": 0,
                           "seconds": {"total": 0.0}}
            else:
                Path(job.memory).parent.mkdir(parents=True, exist_ok=True)
                filled_memory(job.memory, job.attempts, seed=job.seed)
                with EpisodicMemory(job.memory, read_only=True) as mem:
                    labels = [r["label"] for r in mem.attempts()]
                summary = {"round": job.index, "variant": job.variant, "scene": job.scene,
                           "seed": job.seed, "attempts": len(labels),
                           "outcomes": {k: labels.count(k) for k in set(labels)},
                           "truth": {"lifted": labels.count("successful")}, "objects": 5,
                           "removed": labels.count("successful"), "seconds": {"total": 1.0},
                           "ranker": job.ranker}
            out.append(summary)
            if progress:
                progress(summary, k, len(jobs))
        return out


def _jobs(tmp_path, rounds=3):
    return plan_rounds("pile", embodiment="bot", rounds=rounds, attempts=4, backend="oracle",
                       out=tmp_path)


def test_a_rerun_keeps_finished_rounds_and_reruns_the_rest(tmp_path):
    jobs = _jobs(tmp_path)
    ex = FakeExecutor(fail={1})
    first, kept = run_resumable(jobs, ex)
    assert kept == 0 and "error" in first[1] and done(jobs[1]) is None
    assert done(jobs[0]) == first[0]
    Path(jobs[2].memory).write_bytes(b"half a round")  # interrupted: memory, no summary
    summary_path(jobs[2]).unlink()
    again, kept = run_resumable(jobs, ex)
    assert kept == 1 and ex.ran == [0, 1, 2, 1, 2]  # the failed and the interrupted ran again
    assert [s["round"] for s in again] == [0, 1, 2] and all("error" not in s for s in again)
    with EpisodicMemory(jobs[2].memory, read_only=True) as mem:
        assert len(mem.runs()) == 1  # rerun from scratch, not appended to the half round
    third, kept = run_resumable(jobs, ex)
    assert kept == 3 and len(ex.ran) == 5 and third == again


def test_a_summary_of_another_round_is_not_taken(tmp_path):
    jobs = _jobs(tmp_path, rounds=1)
    run_resumable(jobs, FakeExecutor())
    path = summary_path(jobs[0])
    path.write_text(json.dumps({**json.loads(path.read_text()), "round": 7}))
    assert done(jobs[0]) is None


def test_prefix_rounds():
    rounds = [{"attempts": 6}, {"attempts": 2}, {"attempts": 6}]
    assert prefix_rounds(rounds, 1) == 1 and prefix_rounds(rounds, 8) == 2
    assert prefix_rounds(rounds, 9) == 3 and prefix_rounds(rounds, 15) is None


@pytest.fixture
def curve(tmp_path):
    ex = FakeExecutor()
    doc = run_curve(embodiment="bot", sizes=[40, 12, 500], rounds=5, held_out=2, attempts=12,
                    seed=4, out=tmp_path, executor=ex)
    return doc, ex, tmp_path


def test_each_size_learns_from_a_prefix_and_meets_the_same_scenes(curve):
    doc, ex, _ = curve
    small, big, too_many = doc["points"]
    assert (small["target"], small["rounds"], small["attempts"]) == (12, 1, 12)
    assert (big["target"], big["rounds"], big["attempts"]) == (40, 4, 48)
    assert "fewer than 500" in too_many["skipped"] and "held_out" not in too_many
    assert small["evaluated"] == 12 and big["evaluated"] == 48
    assert Path(big["model"]).is_file() and big["held_out"]["attempts"] == 24
    learned = [s for s in json.loads(Path(doc["file"]).read_text())["points"]
               if "variant" in s]
    assert [p["variant"] for p in learned] == ["learned-12", "learned-40"]
    assert len(ex.ran) == 5 + 2 + 2 * 2 and len(set(ex.ran)) == len(ex.ran)
    text = curve_table(doc)
    assert "skipped: the 5 training rounds hold 60 attempts, fewer than 500" in text


def test_a_longer_curve_reuses_the_shorter_ones_rounds(curve):
    doc, ex, out = curve
    again = run_curve(embodiment="bot", sizes=[12, 40, 60], rounds=6, held_out=2, attempts=12,
                      seed=4, out=out, executor=ex)
    assert again["resumed"] == 5 + 2 + 2 * 2  # every round of the shorter curve kept
    assert len(ex.ran) == 11 + 1 + 2  # one more training round, the new size's held-out
    assert [p.get("held_out", {}).get("attempts") for p in again["points"]] == [24, 24, 24]
    assert again["points"][0]["held_out"] == doc["points"][0]["held_out"]


def test_the_plot_is_written(curve, tmp_path):
    doc, _, _ = curve
    path = write_plot(doc, tmp_path / "c.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
