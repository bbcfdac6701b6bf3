"""Report columns on a synthetic memory (no simulation): one column per embodiment, side by side."""

from __future__ import annotations

import numpy as np

from ega.behaviour.memory import EpisodicMemory
from ega.geometry.oppositions import Oppositions
from ega.report import build_report, render


def grasps(egas: list[int]) -> Oppositions:
    n = len(egas)
    return Oppositions(tcp=np.tile(np.eye(4), (n, 1, 1)), aperture=np.full(n, 0.03),
                       sense=np.ones(n, np.int8), ega=np.array(egas, np.int8),
                       parents=np.zeros((n, 2), np.int64), contours=np.zeros((n, 2), np.int64),
                       normal=np.tile([0.0, 0.0, 1.0], (n, 1)), parent_distance=np.full(n, 0.05),
                       source=np.arange(n))


def add_run(mem: EpisodicMemory, embodiment: str, scene: str,
            outcomes: list[tuple[int, str, str, str | None]], backend: str = "oracle",
            config: dict | None = None) -> None:
    """One capture; attempts (ega, sensed label, truth class, lifted object)."""
    run = mem.start_run(embodiment=embodiment, backend=backend, ranker="verticality",
                        scene=scene, seed=0, attempt_budget=len(outcomes),
                        config=config or {}, versions={})
    g = grasps([e for e, *_ in outcomes] + [3])
    verdicts = ["accepted"] * len(outcomes) + ["unreachable"]
    fc = {"hypotheses": len(g), "accepted": len(outcomes), "outside_roi": 0, "unreachable": 1,
          "tool_collision": 0, "no_path": 0, "not_evaluated": 0}
    _, ids = mem.add_capture(run, camera={}, counts={"primitives": 100, "contours": 10,
                                                     "contour_pairs": 45, "similar_pairs": 5,
                                                     "hypotheses": len(g)},
                             filter_counts=fc, timings={}, grasps=g, scores=np.zeros(len(g)),
                             features=np.zeros((len(g), 5)), verdicts=verdicts)
    for k, (_, label, truth, obj) in enumerate(outcomes):
        mem.record_attempt(run, ids[k], label=label, reason="", sensing={}, timings={},
                           truth={"lifted": truth == "held", "object": obj, "truth": truth,
                                  "nearest_object": "can", "in_drop_zone": truth == "held"})
    mem.finish_run(run)


def test_two_embodiments_side_by_side(tmp_path):
    path = tmp_path / "m.db"
    with EpisodicMemory(path) as mem:
        add_run(mem, "rx60_parallel", "single:cup@0",
                [(3, "successful", "held", "cup"), (1, "collision", "collision", None)])
        add_run(mem, "armar3", "single:cup@0",
                [(4, "successful", "held", "cup"), (3, "unstable", "slipped", None),
                 (4, "successful", "held", "box_small")])
    rep = build_report([path])
    assert rep["columns"] == ["armar3", "rx60_parallel"]
    assert rep["successful_ega_types"]["armar3"] == {"EGA 4": {"count": 2, "percent": 100.0}}
    assert rep["successful_ega_types"]["rx60_parallel"] == {"EGA 3": {"count": 1,
                                                                      "percent": 100.0}}
    objects = rep["outcomes_by_object"]
    assert objects["armar3"]["cup"]["successful"] == 1
    assert objects["armar3"]["can"]["unstable"] == 1  # not lifted: the nearest object
    assert objects["rx60_parallel"]["can"]["collision"] == 1
    assert rep["funnel"]["armar3"]["unreachable"] == 1
    assert rep["funnel"]["armar3"]["accepted"] == 3
    assert rep["hypothesis_counts"]["rx60_parallel"]["contours"]["mean"] == 10
    scene = rep["outcomes_by_scene"]["armar3"]["single:cup@0"]
    assert scene["attempts"] == 3 and scene["removed"] == 2 and scene["runs"] == 1
    assert rep["confusion"]["armar3"]["unstable"]["slipped"] == 1
    text = render(rep)
    assert "[A] = armar3" in text and "[B] = rx60_parallel" in text


def test_runs_that_differ_in_backend_or_hand_are_never_pooled(tmp_path):
    """One embodiment, two backends, the arm and the free gripper: three columns."""
    path = tmp_path / "m.db"
    with EpisodicMemory(path) as mem:
        add_run(mem, "rx60_parallel", "pile:1", [(1, "successful", "held", "can")])
        add_run(mem, "rx60_parallel", "pile:1", [(1, "unsuccessful", "none", None)],
                backend="stereo")
        add_run(mem, "rx60_parallel", "pile:1", [(1, "collision", "none", None)],
                config={"free_gripper": True})
    rep = build_report([path])
    assert set(rep["totals"]) == {"rx60_parallel/oracle/arm", "rx60_parallel/stereo/arm",
                                  "rx60_parallel/oracle/free gripper"}
    assert rep["totals"]["rx60_parallel/stereo/arm"]["unsuccessful"] == 1
