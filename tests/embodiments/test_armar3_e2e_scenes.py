"""armar3 end to end, part 1: every preset lies on its counter, inside its workspace, in view.

Checks the generic interface additions the humanoid needs (``SimulationInterface.table``,
``placement``, ``ft_thresholds``; the optional ``kinematics_at``) without running a grasp.
"""

from __future__ import annotations

import numpy as np
import pytest

from ega.embodiments.armar3_hand import Armar3Hand
from ega.sim import Placement, Scene, Workspace, library, load_scene
from ega.sim.embodiment import kinematics_at
from ega.sim.place_on import outside, place_on, region_of_box

PRESETS = ["default", "single:cup", "single:box_small@3", "single:pan@2", "clutter:6",
           "complex-1", "complex-2", "complex-3", "complex-4", "complex-5", "pile", "pile:7",
           "packed", "packed:1000"]


@pytest.fixture(scope="module")
def robot() -> Armar3Hand:
    return Armar3Hand()


@pytest.fixture(scope="module")
def interface(robot):
    return robot.simulation()


def test_interface_gives_counter_placement_and_thresholds(robot, interface):
    assert interface.table == robot.counter()
    assert interface.placement == region_of_box(robot.workspace)
    assert interface.ft_thresholds is not None


@pytest.mark.parametrize("spec", PRESETS)
def test_every_preset_is_laid_out_inside_the_workspace(interface, spec):
    scene = load_scene(spec, workspace=interface.placement)
    placed = place_on(scene, interface.table, interface.placement)
    assert placed.table == interface.table
    assert outside(placed.placements, interface.placement, tol=1e-9) == []


def test_a_scene_laid_out_elsewhere_is_moved_onto_the_region(interface):
    scene = load_scene("default")  # the default region, in front of a floor-standing arm
    moved = place_on(scene, interface.table, interface.placement)
    assert outside(scene.placements, interface.placement)
    assert outside(moved.placements, interface.placement, tol=0.02) == []  # centres moved
    obj = Placement(library.get("cup"), (0.45, -0.25, 0.0))
    kept = place_on(Scene("hand-made", 0, (obj,)), interface.table, interface.placement)
    assert kept.placements[0].position == obj.position  # already inside: not moved


def test_the_default_region_keeps_the_reference_layouts():
    for spec in ("default", "clutter:6", "complex-3", "pile", "packed"):
        a, b = load_scene(spec), load_scene(spec, workspace=Workspace())
        assert [p.position for p in a.placements] == [p.position for p in b.placements]


def test_kinematics_at_falls_back_to_kinematics_for_embodiments_without_it(robot):
    class Old:
        kinematics = object()

    assert kinematics_at(Old())(0.05) is Old.kinematics
    assert kinematics_at(robot)(0.09) is robot.kinematics_at(0.09)


def test_on_the_counter_in_view_of_the_head_cameras(robot):
    from ega.execution import robot_world

    world, sim = robot_world(robot, "complex-1")
    try:
        top = world.scene.table.height
        seg = world.render_stereo().segmentation
        for obj in world.objects:
            assert obj.bounds()[0, 2] > top - 0.01, f"{obj.name} is not on the counter"
            assert np.isin(seg, obj.geom_ids).any() or obj.bounds()[1, 2] < top + 0.2, obj.name
        seen = sum(bool(np.isin(seg, o.geom_ids).any()) for o in world.objects)
        assert seen >= len(world.objects) - 1
    finally:
        world.close()
