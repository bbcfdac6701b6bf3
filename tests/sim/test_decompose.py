"""#13: concave user meshes keep their cavity in the physics (CoACD pieces), the visual mesh
stays whole, decompositions are cached, and scene files / the CLI say what was made."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

from ega.cli import cli
from ega.errors import InputError
from ega.sim import build_world, load_scene
from ega.sim.cache import cache_dir
from ega.sim.decompose import DecomposeParams
from ega.sim.meshes import import_mesh, mesh_object
from ega.sim.objects import COLLISION_GROUP, ObjectDef, Piece
from ega.sim.scene import Placement, Scene
from ega.testing import solids

FAST = DecomposeParams(threshold=0.2, max_pieces=8, resolution=300)
"""Low-resolution CoACD: a couple of seconds per solid."""
BALL_R = 0.012
BALL = ObjectDef("ball", (Piece("sphere", (BALL_R,), (0.0, 0.0, BALL_R)),), 0.01, 0.5,
                 (0.9, 0.1, 0.1))


@pytest.fixture(scope="module")
def mug_stl(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("meshes") / "mug.stl"
    solids.mug().export(path)
    return path


def _ball_in(vessel: ObjectDef, drop: tuple[float, float, float]) -> np.ndarray:
    """Where the centre of a ball dropped at ``drop`` (its lowest point, vessel frame) comes to
    rest, in the vessel's frame [m]."""
    scene = Scene("ball-in-vessel", placements=(
        Placement(vessel, (0.5, 0.0, 0.0)),
        Placement(BALL, (0.5 + drop[0], drop[1], drop[2]))))
    world = build_world(scene)
    try:
        assert world.settle_report is not None and world.settle_report.at_rest
        T = world.objects[0].pose()
        ball = world.data.geom_xpos[world.objects[1].geom_ids[0]]  # the ball's centre
        return np.linalg.inv(T)[:3, :3] @ ball + np.linalg.inv(T)[:3, 3]
    finally:
        world.close()


AXIS_X = solids.MUG_RADIUS - (solids.MUG_RADIUS + 0.066) / 2
"""The cup's axis in the mug object's frame (the frame is centred on the bounding box, which
the handle widens to +x up to 66 mm) [m]."""


def _inside_cup(p: np.ndarray) -> bool:
    radial = np.hypot(p[0] - AXIS_X, p[1])
    return bool(radial < solids.MUG_RADIUS - solids.MUG_WALL and p[2] < solids.MUG_HEIGHT)


def test_a_ball_dropped_into_a_decomposed_mug_stays_inside(mug_stl):
    mug = mesh_object(mug_stl, mass=0.3, decompose=FAST)
    assert len(mug.pieces) > 2 and len(mug.visual) == 1
    p = _ball_in(mug, (AXIS_X, 0.0, solids.MUG_HEIGHT + 0.005))
    assert _inside_cup(p), p
    assert p[2] < solids.MUG_BOTTOM + BALL_R + 0.004, p  # on the cavity's bottom


def test_with_decompose_false_the_ball_rests_on_the_hull(mug_stl):
    mug = mesh_object(mug_stl, mass=0.3, decompose=None)
    assert len(mug.pieces) == 2 and mug.visual == ()
    p = _ball_in(mug, (AXIS_X, 0.0, solids.MUG_HEIGHT + 0.005))
    assert not _inside_cup(p), p
    assert p[2] > solids.MUG_HEIGHT + BALL_R - 0.002, p  # on the hull's top: no cavity


def test_a_bowl_keeps_its_cavity(tmp_path):
    path = tmp_path / "bowl.obj"
    solids.bowl(sections=24).export(path)
    bowl = mesh_object(path, mass=0.2, decompose=FAST)
    p = _ball_in(bowl, (0.01, 0.0, 0.07))
    assert p[2] + BALL_R < solids.BOWL_RIM_HEIGHT - 0.01, p  # the ball's top below the rim
    assert np.hypot(p[0], p[1]) < 0.03, p
    hull = mesh_object(path, mass=0.2, decompose=None)
    assert _ball_in(hull, (0.01, 0.0, 0.07))[2] > solids.BOWL_RIM_HEIGHT + BALL_R - 0.002


def test_the_visual_mesh_is_whole_drawn_and_does_not_collide(mug_stl):
    mug = mesh_object(mug_stl, mass=0.3, decompose=FAST)
    world = build_world(Scene("mug", placements=(Placement(mug, (0.5, 0.0, 0.0)),)))
    try:
        m, o = world.model, world.objects[0]
        visual = [g for g in o.geom_ids if m.geom_contype[g] == 0]
        pieces = [g for g in o.geom_ids if m.geom_contype[g] != 0]
        assert len(visual) == 1 and len(pieces) == len(mug.pieces)
        assert m.geom_conaffinity[visual[0]] == 0 and m.geom_group[visual[0]] == 0
        assert all(m.geom_group[g] == COLLISION_GROUP for g in pieces)
        nv = m.mesh_vertnum[m.geom_dataid[visual[0]]]
        assert nv == len(mug.visual[0].vertices)  # the whole mesh, not a hull
        assert m.body_subtreemass[o.body_id] == pytest.approx(0.3)
        seg = world.render_stereo().segmentation
        assert (seg == visual[0]).sum() > 200 and not np.isin(seg, pieces).any()
    finally:
        world.close()


def _small_concave(path: Path) -> Path:
    solids.bowl(sections=12).export(path)
    return path


def test_a_second_decomposition_is_a_cache_hit(tmp_path, monkeypatch):
    monkeypatch.setenv("EGA_CACHE_DIR", str(tmp_path / "cache"))
    path = _small_concave(tmp_path / "bowl.stl")
    first = import_mesh(path, decompose=FAST)
    assert first.cached is False and first.decompose_seconds > 0
    assert list((cache_dir() / "decompose").glob("*.npz"))
    second = import_mesh(path, decompose=FAST)
    assert second.cached is True and second.decompose_seconds == 0
    assert len(second.obj.pieces) == len(first.obj.pieces) > 1
    for a, b in zip(first.obj.pieces, second.obj.pieces, strict=True):
        np.testing.assert_array_equal(a.vertices, b.vertices)
    other = DecomposeParams(threshold=0.3, max_pieces=4, resolution=300)
    assert import_mesh(path, decompose=other).cached is False
    assert import_mesh(path, decompose=other).cached is True
    solids.bowl(sections=13).export(path)  # other content, same name: a miss
    assert import_mesh(path, decompose=FAST).cached is False


def test_a_convex_mesh_is_not_decomposed_nor_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("EGA_CACHE_DIR", str(tmp_path / "cache"))
    path = tmp_path / "box.stl"
    trimesh.creation.box((0.05, 0.04, 0.03)).export(path)
    r = import_mesh(path)
    assert r.cached is None and len(r.obj.pieces) == 1 and r.obj.visual == ()
    assert not (tmp_path / "cache").exists()


def test_an_open_scan_is_repaired_with_one_warning(tmp_path):
    box = trimesh.creation.box((0.05, 0.04, 0.03))
    box.update_faces(np.arange(len(box.faces)) != 0)  # a hole: one triangle missing
    path = tmp_path / "open.stl"
    box.export(path)
    with pytest.warns(UserWarning, match=r"open.stl: repaired the mesh: filled holes") as rec:
        obj = mesh_object(path)
    assert len([w for w in rec if "repaired" in str(w.message)]) == 1
    r = import_mesh(path)
    assert r.volume == pytest.approx(6e-5, rel=1e-6)  # watertight again
    assert len(obj.pieces) == 1


def _scene(tmp_path: Path, decompose: str) -> Path:
    solids.bowl(sections=12).export(tmp_path / "bowl.stl")
    p = tmp_path / "scene.toml"
    p.write_text(f'[[object]]\nmesh = "bowl.stl"\nposition = [0.5, 0.0]\n{decompose}\n')
    return p


@pytest.mark.parametrize(("value", "field", "problem"), [
    ("decompose = { threshold = 0 }", "object[0].decompose.threshold", "positive number"),
    ("decompose = { threshold = 5.0 }", "object[0].decompose.threshold", r"\[0.01, 1\]"),
    ("decompose = { max_pieces = 0 }", "object[0].decompose.max_pieces", r"\[1, 256\]"),
    ("decompose = { max_pieces = 2.5 }", "object[0].decompose.max_pieces", "integer"),
    ("decompose = { resolution = 10 }", "object[0].decompose.resolution", r"\[100, 20000\]"),
    ("decompose = { pieces = 3 }", "object[0].decompose.pieces", "unknown key"),
    ('decompose = "yes"', "object[0].decompose", "expected true, false or a table"),
])
def test_bad_decompose_values_give_one_line(tmp_path, value, field, problem):
    p = _scene(tmp_path, value)
    with pytest.raises(InputError, match=problem) as exc:
        load_scene(p)
    assert exc.value.field == field and exc.value.source == str(p)
    assert "\n" not in str(exc.value)


def test_decompose_on_a_library_object_is_refused(tmp_path):
    p = tmp_path / "scene.toml"
    p.write_text('[[object]]\nlibrary = "cup"\ndecompose = false\n')
    with pytest.raises(InputError, match=r"object\[0\]\.decompose: only for meshes"):
        load_scene(p)


def test_decompose_settings_reach_the_object(tmp_path):
    off = load_scene(_scene(tmp_path, "decompose = false")).placements[0].obj
    assert len(off.pieces) == 1 and off.visual == ()
    on = load_scene(_scene(tmp_path, "decompose = { threshold = 0.2, max_pieces = 3, "
                                     "resolution = 300 }")).placements[0].obj
    assert 1 < len(on.pieces) <= 3 and len(on.visual) == 1


def test_objects_import_prints_what_the_simulator_uses(tmp_path):
    path = _small_concave(tmp_path / "bowl.stl")
    args = ["objects", "import", str(path), "--threshold", "0.2", "--max-pieces", "8",
            "--mass", "0.25"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    volume = abs(solids.bowl(sections=12).volume) * 1e6
    assert f"volume {volume:.2f} cm³" in res.output
    assert "mass 0.250 kg" in res.output and "bounding box 130.0 x 130.0 x 50.0 mm" in \
        res.output.replace("129.9", "130.0")
    assert "fragments dropped: 0" in res.output and "repairs: none" in res.output
    res = CliRunner().invoke(cli, [*args, "--json"])
    assert res.exit_code == 0, res.output
    row = json.loads(res.output)["meshes"][0]
    assert row["cached"] is True and row["visual_mesh"] and 1 < row["pieces"] <= 8
    assert row["mass"] == 0.25 and row["volume"] == pytest.approx(volume * 1e-6)
    np.testing.assert_allclose(np.subtract(*row["bounds"][::-1])[2], 0.05, atol=1e-6)


def test_objects_import_fails_with_one_line_on_a_broken_file(tmp_path):
    broken = tmp_path / "broken.stl"
    broken.write_text("solid x\n  facet normal 0 0 1\n    outer loop\n")
    res = CliRunner().invoke(cli, ["objects", "import", str(broken)])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ega: error: ") and "broken.stl" in lines[0]
    res = CliRunner().invoke(cli, ["objects", "import", str(broken), "--color", "2,0,0"])
    assert res.exit_code == 2 and "--color" in res.output


def test_the_oracle_sees_the_whole_mesh_not_the_pieces(mug_stl):
    """The oracle reads the drawn geoms (groups 0-2): the visual mesh, whose inner rim is an
    edge; the hidden collision pieces add no edges of their own (their cuts)."""
    from ega.vision_backends.oracle import OracleParams, make_backend

    mug = mesh_object(mug_stl, mass=0.3, decompose=FAST)
    world = build_world(Scene("mug", placements=(Placement(mug, (0.5, 0.0, 0.0)),)))
    try:
        prims = make_backend(OracleParams()).perceive(world.capture())
        T = np.linalg.inv(world.objects[0].pose())
        local = prims.position @ T[:3, :3].T + T[:3, 3]
        whole = trimesh.Trimesh(mug.visual[0].vertices, mug.visual[0].faces)
        _, dist, _ = trimesh.proximity.closest_point_naive(whole, local[local[:, 2] > 0.005])
        assert len(dist) > 50 and np.quantile(dist, 0.95) < 0.003  # on the whole mesh
        radial = np.hypot(local[:, 0] - AXIS_X, local[:, 1])
        inner = np.abs(radial - (solids.MUG_RADIUS - solids.MUG_WALL)) < 0.003
        assert (inner & (np.abs(local[:, 2] - solids.MUG_HEIGHT) < 0.003)).sum() >= 5
    finally:
        world.close()


def _import_in_child(args: tuple[str, str]) -> tuple[bool | None, list[list[float]]]:
    path, cache = args
    import os

    os.environ["EGA_CACHE_DIR"] = cache
    result = import_mesh(Path(path), decompose=FAST)
    return result.cached, [p.vertices.sum(axis=0).tolist() for p in result.obj.pieces]


def test_two_processes_decomposing_one_mesh_compute_it_once(tmp_path):
    """Bench workers load the same scene at once: one computes, the other waits on the lock
    and reads the entry (no torn file, no second CoACD run)."""
    import multiprocessing

    path = _small_concave(tmp_path / "bowl.stl")
    job = (str(path), str(tmp_path / "cache"))
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        (c1, s1), (c2, s2) = pool.map(_import_in_child, [job, job])
    assert sorted([c1, c2]) == [False, True]
    np.testing.assert_allclose(s1, s2)
    assert not list((tmp_path / "cache").rglob("*.tmp.npz"))


def test_random_meshes_take_the_random_tables_decompose(tmp_path):
    solids.bowl(sections=12).export(tmp_path / "bowl.stl")
    p = tmp_path / "scene.toml"
    for value, check in (("decompose = false", lambda o: len(o.pieces) == 1),
                         ("decompose = { threshold = 0.2, max_pieces = 3, resolution = 300 }",
                          lambda o: 1 < len(o.pieces) <= 3)):
        p.write_text(f'[random]\ncount = 1\nfrom = ["*.stl"]\n{value}\n')
        obj = load_scene(p).placements[0].obj
        assert check(obj), (value, len(obj.pieces))
    p.write_text('[random]\ncount = 1\nfrom = ["*.stl"]\ndecompose = { pieces = 3 }\n')
    with pytest.raises(InputError, match=r"random\.decompose\.pieces"):
        load_scene(p)
