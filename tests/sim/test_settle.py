"""Settling: cluttered scenes come to rest with nothing below the floor and no interpenetration."""

from __future__ import annotations

import numpy as np
import pytest

from ega.sim import build_world, load_scene
from ega.sim.settle import FOAM_TOLERANCE, PENETRATION_TOLERANCE, geom_lowest_z


def _check(world):
    r = world.settle_report
    assert r.at_rest and r.ok, r
    assert world.warnings() == {}
    for o in world.objects:
        low = min(geom_lowest_z(world.model, world.data, g) for g in o.geom_ids)
        assert low >= -FOAM_TOLERANCE, o.name
    d = world.data
    floor = world.surface_geom_ids[0]
    for i in range(d.ncon):
        c = d.contact[i]
        if floor not in (c.geom1, c.geom2):
            assert c.dist >= -PENETRATION_TOLERANCE


def test_clutter_of_ten_settles_cleanly():
    world = build_world(load_scene("clutter:10"))
    assert len(world.objects) == 10
    _check(world)


@pytest.mark.parametrize("spec", ["default", "pile", "packed", "complex-1", "complex-3"])
def test_presets_settle(spec):
    _check(build_world(load_scene(spec)))


@pytest.mark.parametrize("spec", ["complex-2", "complex-4", "complex-5", "pile:1", "pile:2",
                                  "packed:1", "clutter:14"])
def test_more_presets_settle(spec):
    _check(build_world(load_scene(spec)))


def test_random_placements_do_not_overlap_before_the_drop():
    for spec in ("clutter:12", "complex-5", "pile:3", "packed:2"):
        scene = load_scene(spec)
        ps = scene.placements
        for i in range(len(ps)):
            for j in range(i):
                assert not ps[i].overlaps(ps[j], margin=0.0), (spec, i, j)


def test_preset_sizes():
    for k, n in zip(range(1, 6), range(8, 13), strict=True):
        assert len(load_scene(f"complex-{k}").placements) == n
    assert len(load_scene("pile").placements) == 5
    assert len(load_scene("packed:4").placements) == 5
    assert load_scene("single:cup@2").placements[0].position != \
        load_scene("single:cup@3").placements[0].position
    assert load_scene("single:cup", pose=2).name == "single:cup@2"


def test_settling_is_deterministic():
    a = build_world(load_scene("pile:1"))
    b = build_world(load_scene("pile:1"))
    for oa, ob in zip(a.objects, b.objects, strict=True):
        assert np.array_equal(oa.pose(), ob.pose())


def test_reset_returns_to_the_settled_state():
    world = build_world(load_scene("default"))
    before = world.objects[0].pose()
    world.data.qvel[:3] = [0.5, 0.0, 1.0]
    world.step(100)
    assert not np.allclose(world.objects[0].pose(), before)
    world.reset()
    assert np.allclose(world.objects[0].pose(), before)


def test_pile_is_a_heap_and_its_walls_are_gone():
    world = build_world(load_scene("pile:1"))
    _check(world)
    names = [world.model.geom(g).name for g in range(world.model.ngeom)]
    assert not any(n.startswith("corral") for n in names)
    xy = np.array([o.pose()[:2, 3] for o in world.objects])
    assert np.max(np.linalg.norm(xy - xy.mean(axis=0), axis=1)) < 0.15


def test_pile_k_names_its_draw_whatever_the_run_seed():
    """`ega run --scene pile:13000` (the CLI passes --seed 0) must run round 13000, not 0."""
    a = load_scene("pile:13000", seed=0)
    b = load_scene("pile:13000")
    c = load_scene("pile", seed=13000)
    names = [[p.obj.name for p in s.placements] for s in (a, b, c)]
    assert names[0] == names[1] == names[2]
    assert [p.position for p in a.placements] == [p.position for p in c.placements]
    assert [p.position for p in a.placements] != \
        [p.position for p in load_scene("pile:0").placements]
