"""Scene files: user meshes, random objects, one-line errors naming the file and the entry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from ega.errors import EgaError, InputError, UnknownNameError
from ega.sim import build_world, load_scene


def _two_part_obj(path: Path) -> Path:
    a = trimesh.creation.box((0.04, 0.04, 0.04))
    b = trimesh.creation.cylinder(radius=0.01, height=0.06, sections=12)
    b.apply_translation((0.0, 0.0, 0.05))
    trimesh.util.concatenate([a, b]).export(path)
    return path


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "scene.toml"
    p.write_text(text)
    return p


def test_user_mesh_scene_builds_settles_and_renders(tmp_path):
    (tmp_path / "meshes").mkdir()
    _two_part_obj(tmp_path / "meshes" / "toy.obj")
    p = _write(tmp_path, """
seed = 3
[[object]]
mesh = "meshes/toy.obj"
color = [0.9, 0.8, 0.1]
mass = 0.1
position = [0.5, -0.1, 0.0]
[[object]]
library = "cup"
position = [0.45, 0.08]
rpy = [0.0, 0.0, 0.4]
[random]
count = 3
from = ["library", "meshes/*.obj"]
""")
    scene = load_scene(p)
    assert scene.seed == 3 and len(scene.placements) == 5
    world = build_world(scene)
    assert world.settle_report.ok, world.settle_report
    toy = world.objects[0]
    assert toy.name == "toy" and len(toy.geom_ids) == 2  # one convex piece per OBJ part
    assert toy.mass == pytest.approx(0.1)
    assert world.model.body_subtreemass[toy.body_id] == pytest.approx(0.1)
    lo, hi = toy.bounds()
    assert np.allclose(hi - lo, [0.04, 0.04, 0.1], atol=2e-3)
    assert np.allclose((lo + hi)[:2] / 2, [0.5, -0.1], atol=3e-3)
    img = world.render_stereo()
    assert np.isin(img.segmentation, toy.geom_ids).sum() > 50
    world.close()


def test_same_seed_same_scene(tmp_path):
    p = _write(tmp_path, "seed = 5\n[random]\ncount = 5\n")
    a, b = load_scene(p), load_scene(p)
    assert [x.obj.name for x in a.placements] == [x.obj.name for x in b.placements]
    assert [x.position for x in a.placements] == [x.position for x in b.placements]
    c = load_scene(p, seed=6)
    assert [x.position for x in c.placements] != [x.position for x in a.placements]


def test_table_camera_and_workspace_sections(tmp_path):
    p = _write(tmp_path, """
[table]
height = 0.3
[camera]
position = [1.0, 0.2, 0.9]
baseline = 0.1
[workspace]
x = [0.4, 0.6]
y = [-0.1, 0.1]
[random]
count = 2
from = ["block", "can"]
""")
    scene = load_scene(p)
    assert scene.surface_height == 0.3 and scene.rig.baseline == 0.1
    for pl in scene.placements:
        assert 0.4 <= pl.position[0] <= 0.6 and -0.1 <= pl.position[1] <= 0.1
        assert pl.obj.name in ("block", "can")


BAD = [
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\n'
     '[[object]]\nlibrary = "can"\nposition = [0.4, 0]\n'
     '[[object]]\nlibrary = "can"\nposition = [0.5, 0.1]\nmass = -1\n',
     "object[2].mass: expected a positive number"),
    ('[[object]]\nlibrary = "spoon"\nposition = [0.5, 0]\n',
     "object[0].library: unknown library object 'spoon'; valid: cup"),
    ('[[object]]\nmesh = "nope.obj"\nposition = [0.5, 0]\n', "object[0].mesh: no such mesh file"),
    ('[[object]]\nmesh = "bad.obj"\nposition = [0.5, 0]\n', "object[0].mesh: "),
    ('[[object]]\nmesh = "flat.obj"\nposition = [0.5, 0]\n', r"object\[0\]\.mesh: .*flat"),
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\ncolour = [1, 0, 0]\n',
     "object[0].colour: unknown key"),
    ("sed = 3\n", "sed: unknown key"),
    ('[[object]]\nlibrary = "cup"\n', "object[0].position: expected a list of 2 or 3"),
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\ncolor = [2, 0, 0]\n',
     r"object\[0\].color: expected a list of 3 numbers in \[0, 1\]"),
    ('[[object]]\nlibrary = "cup"\nmesh = "x.obj"\nposition = [0.5, 0]\n',
     "object[0]: expected exactly one of"),
    ("[random]\ncount = 200\n", "random.count: could not place"),
    ('[random]\ncount = 2\nfrom = ["meshes/*.stl"]\n', r"random\.from: .* matches no file"),
    ("[random]\ncount = -1\n", "random.count: expected a non-negative integer"),
    ("[table]\nheight = 0\n", "table.height: expected a positive number"),
    ("[camera]\nlook_at = [1.15, 0.0, 0.75]\n", "camera.up: camera position and look_at"),
    ("[workspace]\nx = [0.6, 0.4]\n", "workspace.x: expected"),
    ("seed = [\n", "toml: "),
    # physically senseless values are refused, not simulated (#14: a 1e30 kg object fell to
    # z = -78 m; an object at 1e6 m was placed)
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\nmass = 1e30\n',
     "object[0].mass: expected a number in [0.005, 50] kg, got 1e+30"),
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\nmass = 1e-9\n',
     "object[0].mass: expected a number in [0.005, 50] kg"),
    ('[[object]]\nlibrary = "cup"\nposition = [1e6, 0]\n',
     r"object\[0\]\.position: expected numbers in \[-10, 10\] m"),
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0, 5]\n',
     "object[0].position: expected z in [0, 2] m"),
    ('[[object]]\nlibrary = "cup"\nposition = [0.5, 0]\nmass = ' + "9" * 400 + "\n",
     "object[0].mass: expected a positive number"),
    ("[table]\nsize = [0, 0]\n", r"table\.size: expected numbers in \[0.05, 10\] m"),
    ("[camera]\nfocal = 1e-9\n", "camera.focal: expected a number in [50, 20000] px"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_scene_files_give_one_line_errors(tmp_path, text, message):
    (tmp_path / "bad.obj").write_text("this is not a mesh\n")
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_scene(p)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{p}: ")
    import re

    pattern = message if "\\" in message or ".*" in message else re.escape(message)
    assert re.search(pattern, msg), msg


def test_unknown_preset_lists_the_valid_ones():
    with pytest.raises(UnknownNameError, match="valid: .*clutter:<N>.*complex-1"):
        load_scene("nosuch")
    with pytest.raises(EgaError):
        load_scene("clutter:x")
    with pytest.raises(EgaError):
        load_scene("clutter:40")
    with pytest.raises(UnknownNameError):
        load_scene("single:spoon")


def test_missing_scene_file():
    with pytest.raises(InputError, match="no such scene file"):
        load_scene("does/not/exist.toml")


def test_stray_fragments_of_a_scan_are_dropped_with_one_warning(tmp_path):
    """#13: scans with a 2-triangle fragment beside the object were refused ("part 1 is flat
    or degenerate"); now the fragment is dropped and the object is recentred without it."""
    from ega.sim.meshes import mesh_object

    body = trimesh.creation.box((0.05, 0.04, 0.06))
    sliver = trimesh.Trimesh([[0.2, 0.0, 0.0], [0.201, 0.0, 0.0], [0.2, 0.001, 0.0],
                              [0.2, 0.0, 0.001]], [[0, 1, 2], [0, 2, 3]])  # flat, far away
    crumb = trimesh.creation.box((0.004, 0.004, 0.004))
    crumb.apply_translation((-0.1, 0.0, 0.0))
    path = tmp_path / "scan.stl"
    trimesh.util.concatenate([body, sliver, crumb]).export(path)
    with pytest.warns(UserWarning, match=r"scan.stl: dropped 2 stray fragment\(s\)"):
        obj = mesh_object(path)
    assert len(obj.pieces) == 1
    v = obj.pieces[0].vertices
    np.testing.assert_allclose(v.max(axis=0) - v.min(axis=0), [0.05, 0.04, 0.06], atol=1e-9)
    np.testing.assert_allclose((v.max(axis=0) + v.min(axis=0))[:2], 0.0, atol=1e-9)
    flat = tmp_path / "flat.stl"
    sliver.export(flat)
    with pytest.raises(InputError, match="flat.stl is flat or degenerate"):
        mesh_object(flat)


def test_an_obj_mug_with_a_handle_splits_into_its_parts(tmp_path):
    """trimesh splits OBJ parts with networkx (a declared dependency now)."""
    import networkx  # noqa: F401 - installed with ega

    from ega.sim.meshes import mesh_object

    cup = trimesh.creation.annulus(r_min=0.035, r_max=0.04, height=0.09)
    handle = trimesh.creation.box((0.01, 0.02, 0.05))
    handle.apply_translation((0.05, 0.0, 0.0))
    path = tmp_path / "mug.obj"
    trimesh.util.concatenate([cup, handle]).export(path)
    obj = mesh_object(path, decompose=None)  # one convex hull per part
    assert len(obj.pieces) == 2
