"""Which objects a run left, and why: the furthest filter stage their hypotheses reached."""

from __future__ import annotations

import numpy as np

from ega.behaviour.coverage import coverage, coverage_lines, instance_names, library_name, why_left

ZONE = np.array([[0.0, 0.4, 0.0], [0.2, 0.6, 0.3]])


def test_repeated_names_become_instances_and_back():
    assert instance_names(["cup", "can", "cup", "cup"]) == ["cup", "can", "cup#2", "cup#3"]
    assert library_name("cup#3") == "cup" and library_name("box_small") == "box_small"


def test_the_furthest_stage_names_each_object_left():
    names = ["cup", "can", "cup", "block"]
    centres = np.array([[0.4, 0.0, 0.05], [0.1, 0.5, 0.02],  # the can is in the drop zone
                        [0.45, 0.1, 0.05], [0.5, -0.1, 0.02]])
    aimed = np.array([0, 0, 0, 2, 1, -1])
    verdicts = ["no_room", "unreachable", "outside_roi", "tool_collision", "accepted",
                "accepted"]
    left = why_left(names, centres, ZONE, aimed, verdicts)
    assert left == {"cup": "unreachable", "cup#2": "tool_collision", "block": "no_hypotheses"}


def test_coverage_pools_rounds_most_often_left_first():
    rounds = [{"placed": ["cup", "can"], "left": {"cup": "no_room"}},
              {"placed": ["cup", "cup#2", "block"], "left": {"cup": "no_room",
                                                             "cup#2": "unreachable"}},
              {"placed": ["block"], "left": {}}]
    cover = coverage(rounds)
    assert list(cover) == ["cup", "block", "can"]
    assert cover["cup"] == {"placed": 3, "left": 3, "why": {"no_room": 2, "unreachable": 1}}
    assert cover["block"] == {"placed": 2, "left": 0, "why": {}}
    lines = coverage_lines(cover)
    assert len(lines) == 1 and "cup" in lines[0] and "left  3 of  3: no room 2, unreachable 1" \
        in lines[0]


def test_objects_heaped_in_the_drop_zone_count_as_in_it():
    from ega.sim.embodiment import in_drop_zone

    points = np.array([[0.1, 0.5, 0.02],   # on the bin's floor
                       [0.1, 0.45, 0.16],  # on top of others, above the box's top (0.3 here)
                       [0.1, 0.45, 0.45],
                       [0.3, 0.5, 0.02],   # beside the bin
                       [0.1, 0.5, -0.05]])  # below its floor (fell through the table)
    assert in_drop_zone(points, ZONE).tolist() == [True, True, True, False, False]
    left = why_left(["a", "b"], points[[2, 3]], ZONE, np.array([1]), ["no_room"])
    assert left == {"b": "no_room"}
