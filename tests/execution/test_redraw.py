"""A drawn preset whose objects do not fit the embodiment's placement region is drawn again
(``ega.execution.robot.robot_world``), as one whose objects settle on the robot is."""

from __future__ import annotations

import pytest

from ega.execution.robot import robot_world
from ega.plugins.manager import get_plugin_manager
from ega.sim.placing import UnplaceableDraw
from ega.sim.presets import load_scene


@pytest.fixture(scope="module")
def rx60():
    return get_plugin_manager().embodiments.get("rx60_parallel").factory()


def test_a_draw_that_does_not_fit_is_drawn_again(rx60):
    from ega.execution.robot import placement_region

    region = placement_region(rx60, rx60.simulation())
    with pytest.raises(UnplaceableDraw):  # the first draw of this seed does not fit
        load_scene("clutter:5", seed=61038, workspace=region)
    world, _ = robot_world(rx60, "clutter:5", seed=61038, use_rig=False)
    try:
        assert len(world.objects) == 5
    finally:
        world.close()


def test_a_scene_that_never_fits_is_one_line(rx60):
    with pytest.raises(UnplaceableDraw, match=r"^clutter:40: scene: could not place"):
        robot_world(rx60, "clutter:40", seed=1, use_rig=False)
