"""The exploration loop on fakes (``ega.behaviour.loop.explore``): no simulator, no plugins,
no SQLite; each test runs in milliseconds."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from ega.behaviour.exploration import RunConfig, RunSummary
from ega.behaviour.loop import LoopParts, explore
from ega.errors import EgaError
from ega.geometry.oppositions import Oppositions


def grasps_at(xs: list[float]) -> Oppositions:
    """Top-down EGA 1 grasps at x = ``xs`` [m] (y = 0, z = 0.1), 5 cm apart or more."""
    n = len(xs)
    tcp = np.tile(np.diag([1.0, -1.0, -1.0, 1.0]), (n, 1, 1))
    tcp[:, 0, 3], tcp[:, 2, 3] = xs, 0.1
    return Oppositions(tcp=tcp, aperture=np.full(n, 0.05), sense=np.ones(n, np.int8),
                       ega=np.ones(n, np.int8), parents=np.zeros((n, 2), np.int64),
                       contours=np.zeros((n, 2), np.int64), normal=np.tile([0, 0, 1.0], (n, 1)),
                       parent_distance=np.full(n, 0.05), source=np.arange(n))


@dataclass
class Filtered:
    accepted: list[int]
    verdict: list[str]
    paths: dict[int, Any] = field(default_factory=dict)

    def funnel(self) -> str:
        return f"{len(self.verdict)} ranked, {len(self.accepted)} accepted"


@dataclass
class Recorder:
    captures: list[list[float]] = field(default_factory=list)
    attempts: list[tuple[int, str]] = field(default_factory=list)
    finished: int = 0

    def store_capture(self, capture, prims, hyps, grasps, scores, filtered, timer) -> list[int]:
        self.captures.append([float(x) for x in grasps.position[:, 0]])
        return list(range(100 * len(self.captures), 100 * len(self.captures) + len(grasps)))

    def record_attempt(self, hypothesis_id, result, aimed_at) -> None:
        self.attempts.append((hypothesis_id, result.label.value))

    def finish(self) -> None:
        self.finished += 1


def result(label: str) -> Any:
    held = label == "successful"
    return SimpleNamespace(label=SimpleNamespace(value=label), ground_truth=SimpleNamespace(
        truth=SimpleNamespace(value="held" if held else "not held"), in_drop_zone=held))


def parts(outcomes: dict[float, str], xs=(0.3, 0.4, 0.5), accept: int = 1,
          recorder: Recorder | None = None, score=None) -> tuple[LoopParts, list[float]]:
    """A scene that offers grasps at ``xs``, ranked by x (lowest first), the filter accepting
    the first ``accept`` of them; executing the one at x gives ``outcomes[x]``
    (``unsuccessful`` when absent), and a successful one takes its object away. The list
    collects the x of every executed grasp."""
    executed: list[float] = []
    gone: set[float] = set()
    camera = SimpleNamespace(position=np.zeros(3), optical_axis=np.array([0.0, 0.0, -1.0]))
    capture = SimpleNamespace(calibration=SimpleNamespace(left=camera))

    def select(prims, hyps, grasps):
        n = len(grasps)
        return Filtered(list(range(min(accept, n))), ["accepted"] * min(accept, n)
                        + ["not evaluated"] * max(0, n - accept)), None

    def execute(grasps, k, filtered, carry, prims):
        x = round(float(grasps.position[k, 0]), 3)
        executed.append(x)
        label = outcomes.get(x, "unsuccessful")
        if label == "successful":
            gone.add(x)
        return result(label)

    return LoopParts(
        capture=lambda: capture, perceive=lambda cap: "primitives",
        propose=lambda cap, prims: SimpleNamespace(
            grasps=grasps_at([x for x in xs if x not in gone]), relations=None, counts={}),
        score=score or (lambda grasps, context: -grasps.position[:, 0]),
        select=select, execute=execute, recorder=recorder or Recorder(),
        aimed_at=lambda point: "box", left_behind=lambda grasps, verdicts: {"box": "left"},
        rng=np.random.default_rng(0)), executed


def run(parts_: LoopParts, attempts: int = 5, **cfg: Any) -> RunSummary:
    config = RunConfig("fake", attempts=attempts, **cfg)
    return explore(config, parts_, RunSummary(1, config), [], [])


def test_a_failed_grasp_is_not_retried_and_the_run_stops_when_nothing_is_left():
    p, executed = parts({})
    t0 = time.perf_counter()
    summary = run(p, attempts=5)
    assert time.perf_counter() - t0 < 0.5
    assert executed == [0.3, 0.4, 0.5]  # best first, each once
    assert summary.attempts == 3 and summary.outcomes == {"unsuccessful": 3}
    assert summary.captures == 4 and summary.stop_reason.startswith("nothing left to try")
    assert p.recorder.captures[-1] == [] and p.recorder.finished == 1
    assert summary.left == {"box": "left"}


def test_a_grasp_that_changes_the_scene_ends_the_capture():
    """With three accepted per capture, an unsuccessful attempt goes on to the next accepted
    grasp; a successful one looks again."""
    p, executed = parts({0.4: "successful"}, accept=3)
    summary = run(p, attempts=3)
    assert executed == [0.3, 0.4, 0.5]
    assert summary.captures == 2  # 0.3 failed, 0.4 succeeded → look again → 0.5
    assert [label for _, label in p.recorder.attempts] == ["unsuccessful", "successful",
                                                           "unsuccessful"]
    assert p.recorder.attempts[0][0] == 100 and p.recorder.attempts[2][0] == 200
    assert summary.lifted == 1 and summary.removed == 1
    assert summary.stop_reason == "attempt budget of 3 spent"
    assert len(summary.to_grasp) == 2


def test_a_collision_keeps_grasps_further_away_and_failures_in_a_row_end_the_run():
    near = (0.3, 0.32, 0.6)  # 2 cm from the first: a repeat after a collision, not otherwise
    p, executed = parts({0.3: "collision"}, xs=near)
    summary = run(p, attempts=5, max_failures=2)
    assert executed == [0.3, 0.6]
    assert summary.stop_reason == "2 failures in a row" and summary.attempts == 2
    p, executed = parts({0.3: "unsuccessful"}, xs=near)
    run(p, attempts=2)
    assert executed == [0.3, 0.32]  # an unsuccessful attempt only keeps 1 cm away


def test_a_ranker_that_fails_closes_the_run_and_raises():
    def broken(grasps, context):
        raise EgaError("ranker 'x' returned NaN")

    recorder = Recorder()
    p, executed = parts({}, recorder=recorder, score=broken)
    with pytest.raises(EgaError, match="NaN"):
        run(p)
    assert recorder.finished == 1 and executed == [] and recorder.captures == []


def test_progress_and_attempt_callbacks_see_every_attempt():
    seen: list[tuple[int, int, str]] = []
    p, _ = parts({0.5: "successful"})
    p.progress = lambda done, budget, label: seen.append((done, budget, label))
    shown: list[int] = []
    p.on_attempt = lambda k, res: shown.append(k)
    run(p, attempts=3)
    assert seen == [(1, 3, "unsuccessful"), (2, 3, "unsuccessful"), (3, 3, "successful")]
    assert shown == [0, 0, 0]  # each time the best fresh grasp, at index 0 after ranking
