"""Scenes are laid out where the robot can work: objects inside its region of interest, none
settled on the robot (a drawn scene whose objects do is drawn again)."""

from __future__ import annotations

import numpy as np
import pytest

from ega.execution.robot import objects_on_robot, objects_outside, placement_region, robot_world
from ega.plugins.manager import get_plugin_manager
from ega.sim.placing import PILE_MAX_HEIGHT


@pytest.fixture(scope="module")
def rx60():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


def test_placement_region_lies_inside_the_region_of_interest(rx60):
    region = placement_region(rx60, rx60.simulation())
    box = np.asarray(rx60.workspace)
    assert box[0, 0] < region.x[0] < region.x[1] < box[1, 0]
    assert box[0, 1] < region.y[0] < region.y[1] < box[1, 1]


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_pile_that_first_falls_onto_the_robot_is_drawn_again(rx60):
    # pile:7006's first draw needs a redraw on the RX60 (it failed before redraws took a fresh
    # robot spec); whatever the draw, the world that comes back is workable
    world, _ = robot_world(rx60, "pile:7006")
    assert len(world.objects) == 5
    assert objects_on_robot(world) == []
    assert objects_outside(world, rx60.workspace) == []


def test_piles_start_below_the_waiting_hand():
    from ega.sim.presets import pile

    for k in range(6):
        assert max(p.z_range()[1] for p in pile(k).placements) <= PILE_MAX_HEIGHT + 0.15
        assert max(p.position[2] for p in pile(k).placements) <= PILE_MAX_HEIGHT


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_complex_heap_on_a_small_region_settles_off_the_robot():
    # ARMAR-III's region is 0.18 × 0.30 m: complex-5's 12 objects heap up and, drawn freely,
    # tumbled onto the torso in 5 of 6 draws (the round failed). Redraws settle inside walls
    # around the heap; the world that comes back has every object and none on the robot.
    from ega.sim.presets import complex_scene

    armar = get_plugin_manager().embodiments.get("armar3").factory()
    region = placement_region(armar, armar.simulation())
    walled = complex_scene(5, region, redraw=1, layout=47014)
    assert walled.corral is not None and len(walled.corral) == 4
    x, y, hx, hy = walled.corral
    assert x - hx <= region.x[0] and region.x[1] <= x + hx
    assert complex_scene(5, region, redraw=0, layout=47014).corral is None
    world, _ = robot_world(armar, "complex-5:47014")
    assert len(world.objects) == 12
    assert objects_on_robot(world) == []
