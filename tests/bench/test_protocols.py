"""Bench protocols: which rounds, seeds, budgets and stop rules (no simulation)."""

from __future__ import annotations

import pytest

from ega.bench import plan_rounds, round_seed
from ega.errors import EgaError, UnknownNameError


def test_single_rounds_are_objects_times_poses(tmp_path):
    jobs = plan_rounds("single", embodiment="rx60_parallel", rounds=2, seed=1,
                       objects=["can", "cup"], out=tmp_path)
    assert [j.scene for j in jobs] == ["single:can@0", "single:can@1", "single:cup@0",
                                       "single:cup@1"]
    assert [j.seed for j in jobs] == [1000, 1001, 1002, 1003]
    assert all(j.attempts == 3 and j.max_failures == 0 for j in jobs)
    assert len({j.memory for j in jobs}) == 4
    assert all(j.memory.startswith(str(tmp_path / "single" / "ega+verticality")) for j in jobs)


def test_complex_and_clutter_protocols():
    jobs = plan_rounds("complex", embodiment="rx60_parallel", attempts=5)
    assert [j.scene for j in jobs] == [f"complex-{k}" for k in range(1, 6)]
    assert all(j.attempts == 5 for j in jobs)
    more = plan_rounds("complex", embodiment="rx60_parallel", rounds=2, seed=41)
    assert [j.scene for j in more][4:6] == ["complex-5:41000", "complex-1:41001"]


def test_complex_rounds_lay_the_same_objects_out_anew():
    """A deterministic backend ran the same five rounds again when every round had the fixed
    layout: 20 rounds counted 5, four times each."""
    from ega.sim import load_scene

    fixed, again = load_scene("complex-3"), load_scene("complex-3:41002")
    assert [p.obj.name for p in fixed.placements] == [p.obj.name for p in again.placements]
    assert [p.position for p in fixed.placements] != [p.position for p in again.placements]
    assert [p.position for p in load_scene("complex-3:41002").placements] == \
        [p.position for p in again.placements]
    assert again.name == "complex-3:41002"
    pile = plan_rounds("pile", embodiment="rx60_parallel", rounds=3, seed=2)
    assert [j.scene for j in pile] == ["pile:2000", "pile:2001", "pile:2002"]
    assert all(j.max_failures == 2 and j.attempts == 15 for j in pile)
    assert round_seed(2, 1) == 2001


def test_compare_runs_every_variant_on_the_same_scenes():
    jobs = plan_rounds("packed", embodiment="rx60_parallel", rounds=2,
                       variants=["ega+verticality", "ega+random", "antipodal"])
    assert [j.index for j in jobs] == list(range(6))
    by_variant = {}
    for j in jobs:
        by_variant.setdefault(j.variant, []).append((j.scene, j.seed))
    assert len({tuple(v) for v in by_variant.values()}) == 1
    antipodal = [j for j in jobs if j.variant == "antipodal"]
    assert {(j.grasp_source, j.ranker) for j in antipodal} == {("antipodal", "proposed")}


def test_bad_names_list_the_valid_ones():
    with pytest.raises(UnknownNameError, match="valid: complex, packed, pile, single"):
        plan_rounds("heap", embodiment="rx60_parallel")
    with pytest.raises(UnknownNameError, match="valid: antipodal, ega\\+random"):
        plan_rounds("pile", embodiment="rx60_parallel", variants=["gpd"])
    with pytest.raises(UnknownNameError, match="unknown library object 'spoon'"):
        plan_rounds("single", embodiment="rx60_parallel", objects=["spoon"])
    with pytest.raises(EgaError, match="at least one round"):
        plan_rounds("pile", embodiment="rx60_parallel", rounds=0)
