"""The object library: every object compiles, settles quietly, and hollow objects are hollow."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ega.errors import UnknownNameError
from ega.sim import build_world, library, load_scene

NAMES = library.names()


def test_library_has_the_papers_kinds_of_objects():
    assert len(NAMES) >= 14
    for kind in ("cup", "mug", "pan", "pot", "bowl", "box", "can", "tape", "jug", "plate",
                 "block", "heavy"):
        assert any(kind in n for n in NAMES), kind
    colours = [library.get(n).color for n in NAMES]
    assert len(set(colours)) < len(colours)  # several objects share a colour
    assert library.get("heavy").mass >= 5.0


@pytest.mark.parametrize("name", NAMES)
def test_object_is_well_formed(name):
    o = library.get(name)
    assert o.name == name and o.mass > 0 and o.friction > 0 and o.description
    assert all(0.0 <= c <= 1.0 for c in o.color)
    lo, hi = o.bounds()
    assert abs(lo[2]) < 1e-9 and np.all(lo[:2] < 0) and np.all(hi[:2] > 0)
    assert np.isclose(sum(o.piece_masses()), o.mass)
    # something suits a gripper opening 68 mm: a dimension, or a wall to pinch
    assert min(o.size) <= 0.068 or "hollow" in o.tags


@pytest.mark.parametrize("name", NAMES)
def test_object_compiles_and_settles_without_warning(name):
    world = build_world(load_scene(f"single:{name}"))
    report = world.settle_report
    assert report.at_rest and report.ok, report
    assert world.warnings() == {}
    (obj,) = world.objects
    assert obj.name == name and obj.geom_ids and obj.mass == library.get(name).mass
    assert np.isclose(world.model.body_subtreemass[obj.body_id], obj.mass)


@pytest.mark.parametrize("name", ["cup", "mug", "bowl", "pot", "jug", "tape"])
def test_hollow_objects_are_open_inside(name):
    world = build_world(load_scene(f"single:{name}"))
    (obj,) = world.objects
    T = obj.pose()
    height = obj.definition.size[2]
    # a vertical ray down the axis hits nothing of the object above its bottom (or nothing)
    start = T[:3, 3] + np.array([0.0, 0.0, height + 0.05])
    geomid = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(world.model, world.data, start, np.array([0.0, 0.0, -1.0]), None, 1,
                         -1, geomid)
    assert dist > height + 0.05 - 0.01
    # and a finger-sized box fits between the axis and the wall
    inner = min(abs(p.pos[0]) - p.size[0] for p in obj.definition.pieces
                if p.kind == "box" and abs(p.pos[1]) < 1e-9 and p.pos[0] > 0)
    assert inner > 0.02


def test_unknown_object_lists_the_valid_names():
    with pytest.raises(UnknownNameError, match="valid: .*cup"):
        library.get("spoon")
