"""The exploration loop of the paper's Fig. 10, on injected collaborators.

:func:`explore` looks, proposes, ranks, filters and executes until the budget is spent or
nothing is left to try; everything it talks to comes in :class:`LoopParts`: the camera, the
vision backend, the grasp source, the ranker, the filter stage, the executor, the memory and
two questions to the world (which object is nearest a point, what is left at the end). It
imports neither the simulator nor SQLite: :class:`~ega.behaviour.exploration.Exploration`
wires the real parts, the tests fakes that run in milliseconds.

Rules it applies (:class:`~ega.behaviour.exploration.RunConfig`):

- a hypothesis that repeats a failed attempt (same EGA type, P_TCP within
  ``repeat_distance``, or ``repeat_distance_after_collision`` after a collision, and the
  approach within ``repeat_angle``) is not retried;
- one with ``give_up_after`` failures within ``give_up_radius`` is not tried;
- an attempt that changes the scene (:data:`~ega.outcome.SCENE_CHANGING`) ends the capture;
- ``max_failures`` failures in a row end the run.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ega.errors import EgaError
from ega.geometry.oppositions import Oppositions
from ega.grasping.rankers import rank
from ega.outcome import SCENE_CHANGING
from ega.specs import Capture, RankingContext
from ega.timing import StageTimer

if TYPE_CHECKING:
    from ega.behaviour.exploration import RunConfig, RunSummary
    from ega.primitives import PrimitiveSet

STAGES = ("capture", "perception", "hypotheses", "ranking", "filtering", "execution")
TO_GRASP = ("perception", "hypotheses", "ranking", "filtering")
"""The stages from a capture to its chosen grasp (the images in hand to a grasp to execute)."""

log = logging.getLogger(__name__)

Tried = list[tuple[int, NDArray[np.float64]]]
"""(EGA type, T_world_tcp) of attempts."""


class Recorder(Protocol):
    """Where the loop writes what it did (the episodic memory, or a fake)."""

    def store_capture(self, capture: Capture, prims: PrimitiveSet, hyps: Any,
                      grasps: Oppositions, scores: NDArray, filtered: Any,
                      timer: StageTimer) -> list[int]:
        """Store one capture with its ranked grasps; the hypothesis ids, one per grasp."""
        ...

    def record_attempt(self, hypothesis_id: int, result: Any, aimed_at: str | None) -> None:
        """Store one executed attempt."""
        ...

    def finish(self) -> None:
        """Mark the run finished."""
        ...


@dataclass
class LoopParts:
    """The collaborators of one run's loop.

    Attributes:
        capture: the next capture (images, calibration, the mapped workspace).
        perceive: a capture → its 3D primitives.
        propose: (capture, primitives) → hypotheses (``.grasps`` Oppositions, ``.relations``,
            ``.counts``).
        score: (grasps, context) → (N,) checked scores (higher first).
        select: (primitives, hypotheses, ranked grasps) → (the filter result: ``accepted``,
            ``verdict``, ``paths``, ``funnel()``; what ``execute`` needs to plan the carry).
        execute: (grasps, index, filter result, carry planner, primitives) → an execution
            result (``label.value``, ``ground_truth.truth.value``, ``ground_truth.
            in_drop_zone``).
        recorder: the memory.
        aimed_at: a point [m] → the name of the nearest object (ground truth, recorded).
        left_behind: (the last capture's grasps, their verdicts) → what stayed and why.
        rng: the run's generator (the ranking context's).
        on_capture: called with (primitives, grasps, filter result) after each capture.
        on_attempt: called with (grasp index, result) after each attempt.
        progress: called with (attempts done, budget, label) after each attempt.
    """

    capture: Callable[[], Capture]
    perceive: Callable[[Capture], PrimitiveSet]
    propose: Callable[[Capture, PrimitiveSet], Any]
    score: Callable[[Oppositions, RankingContext], NDArray]
    select: Callable[[PrimitiveSet, Any, Oppositions], tuple[Any, Any]]
    execute: Callable[[Oppositions, int, Any, Any, PrimitiveSet], Any]
    recorder: Recorder
    aimed_at: Callable[[NDArray], str | None]
    left_behind: Callable[[Oppositions, list[str]], dict[str, str]]
    rng: np.random.Generator
    on_capture: Callable[[PrimitiveSet, Oppositions, Any], None] | None = None
    on_attempt: Callable[[int, Any], None] | None = None
    progress: Callable[[int, int, str], None] | None = None


def given_up(grasps: Oppositions, tried: Sequence[tuple[int, NDArray]], radius: float,
             after: int) -> NDArray[np.bool_]:
    """(N,) grasps with at least ``after`` tried TCPs within ``radius`` [m] (none for
    ``after`` 0)."""
    if after <= 0 or len(tried) < after or not len(grasps):
        return np.zeros(len(grasps), dtype=bool)
    places = np.array([T[:3, 3] for _, T in tried])
    d = np.linalg.norm(grasps.position[:, None, :] - places[None, :, :], axis=2)
    return (d <= radius).sum(axis=1) >= after


def similar_to(grasps: Oppositions, tried: Sequence[tuple[int, NDArray]], distance: float,
               angle: float) -> NDArray[np.bool_]:
    """(N,) grasps that repeat a tried (EGA, TCP) within ``distance`` [m] and ``angle`` [rad]."""
    out = np.zeros(len(grasps), dtype=bool)
    cos_max = math.cos(angle)
    for ega, T in tried:
        near = np.linalg.norm(grasps.position - T[:3, 3], axis=1) <= distance
        aligned = grasps.approach @ T[:3, 2] >= cos_max
        out |= (grasps.ega == ega) & near & aligned
    return out


def explore(cfg: RunConfig, parts: LoopParts, summary: RunSummary, tried: Tried,
            collided: Tried) -> RunSummary:
    """Run the loop until ``cfg.attempts`` attempts are counted in ``summary`` (which may
    already hold a resumed run's) or nothing is left to try; ``tried`` / ``collided``: the
    attempts so far that did not succeed / that collided (extended in place). Sets
    ``summary.stop_reason``; marks the run finished (also when the ranker fails)."""
    timer = summary.timer
    failures = 0
    last: tuple[Oppositions, list[str]] | None = None
    while summary.attempts < cfg.attempts:
        with timer.stage("capture"):  # the simulated camera: not the method's time
            capture = parts.capture()
        before = sum(timer.seconds.get(s, 0.0) for s in TO_GRASP)
        with timer.stage("perception"):
            prims = parts.perceive(capture)
        with timer.stage("hypotheses"):
            hyps = parts.propose(capture, prims)
            grasps = hyps.grasps
            fresh = ~(similar_to(grasps, tried, cfg.repeat_distance, cfg.repeat_angle)
                      | similar_to(grasps, collided, cfg.repeat_distance_after_collision,
                                   cfg.repeat_angle)
                      | given_up(grasps, tried, cfg.give_up_radius, cfg.give_up_after))
            grasps = grasps.take(fresh)
        with timer.stage("ranking"):
            left = capture.calibration.left
            context = RankingContext(left.position, left.optical_axis, parts.rng)
            try:
                scores = parts.score(grasps, context)
            except EgaError:  # the run cannot go on: close it, keep what it did
                parts.recorder.finish()
                raise
            order = rank(scores)
            grasps, scores = grasps.take(order), scores[order]
        with timer.stage("filtering"):
            filtered, carry_planner = parts.select(prims, hyps, grasps)
        if filtered.accepted:  # a capture that chose a grasp
            summary.to_grasp.append(sum(timer.seconds.get(s, 0.0) for s in TO_GRASP) - before)
        summary.hypotheses += len(grasps)
        summary.captures += 1
        hyp_ids = parts.recorder.store_capture(capture, prims, hyps, grasps, scores, filtered,
                                               timer)
        if parts.on_capture is not None:
            parts.on_capture(prims, grasps, filtered)
        summary.last_funnel = filtered.funnel()
        log.info("capture %d: %s", summary.captures, summary.last_funnel)
        last = (grasps, list(filtered.verdict))
        if not filtered.accepted:
            summary.stop_reason = ("nothing left to try: no hypothesis passed the "
                                   f"filters ({summary.last_funnel})")
            break
        for k in filtered.accepted:
            aimed_at = parts.aimed_at(grasps.position[k])
            with timer.stage("execution"):
                result = parts.execute(grasps, k, filtered, carry_planner, prims)
            label = result.label.value
            parts.recorder.record_attempt(hyp_ids[k], result, aimed_at)
            log.info("attempt %d: EGA %d at %s: %s", summary.attempts + 1, int(grasps.ega[k]),
                     aimed_at or "nothing", label)
            truth = result.ground_truth
            summary.count(label, int(grasps.ega[k]))
            summary.lifted += truth.truth.value == "held"
            summary.removed += bool(truth.in_drop_zone)
            if parts.on_attempt is not None:
                parts.on_attempt(k, result)
            if parts.progress is not None:
                parts.progress(summary.attempts, cfg.attempts, label)
            if label != "successful":
                tried.append((int(grasps.ega[k]), grasps.tcp[k]))
            if label == "collision":
                collided.append(tried[-1])
            failures = 0 if label == "successful" else failures + 1
            if label in SCENE_CHANGING or summary.attempts >= cfg.attempts or \
                    0 < cfg.max_failures <= failures:
                break
        if 0 < cfg.max_failures <= failures:
            summary.stop_reason = f"{failures} failures in a row"
            break
    else:
        summary.stop_reason = f"attempt budget of {cfg.attempts} spent"
    parts.recorder.finish()
    log.info("run ends: %s", summary.stop_reason)
    if last is not None:
        summary.left = parts.left_behind(*last)
    return summary
