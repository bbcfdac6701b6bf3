"""Scenes are laid out where the robot can work: objects inside its region of interest, none
settled on the robot (a drawn scene whose objects do is drawn again)."""

from __future__ import annotations

import numpy as np
import pytest

from ega.execution.robot import objects_on_robot, objects_outside, placement_region, robot_world
from ega.plugins import get_plugin_manager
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
