"""Grain on the simulated surfaces (``ega.sim.textures``, ``Scene.look``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ega.cli.base import LOOK_CHOICES
from ega.errors import InputError, UnknownNameError
from ega.sim.textures import CONTRAST, LOOKS, MEAN, SIDE, grain

sim = pytest.importorskip("ega.sim")


def test_grain_has_its_mean_and_contrast_and_tiles_without_seams() -> None:
    faces = np.frombuffer(grain(7), np.uint8).reshape(6 * SIDE, SIDE, 3)[:, :, 0] / 255.0
    assert faces.mean() == pytest.approx(MEAN, abs=0.01)
    assert faces.std() == pytest.approx(CONTRAST, rel=0.1)
    face = faces[:SIDE]
    # periodic: the step across the wrap is no larger than a step inside the face
    inside = np.abs(np.diff(face, axis=1)).mean()
    across = np.abs(face[:, 0] - face[:, -1]).mean()
    assert across < 1.5 * inside
    assert grain(7) == grain(7) and grain(7) != grain(8)


def test_look_choices_of_the_cli_are_the_looks() -> None:
    assert set(LOOK_CHOICES) == set(LOOKS)


def _world(look: str):
    try:
        return sim.build_world(dataclasses.replace(sim.load_scene("default"), look=look),
                               settle=False)
    except UnknownNameError:
        raise
    except Exception as exc:  # no offscreen GL on this machine
        pytest.skip(f"cannot build the simulated scene: {exc}")


def test_textured_world_is_grained_and_the_oracle_colours_follow() -> None:
    from ega.vision_backends.oracle.colours import geom_colours

    textured, flat = _world("textured"), _world("flat")
    gid = sorted(textured.object_geom_ids)[0]
    assert textured.model.geom_matid[gid] >= 0 and flat.model.geom_matid[gid] < 0
    c_tex, c_flat = geom_colours(textured.model)[gid, :3], geom_colours(flat.model)[gid, :3]
    np.testing.assert_allclose(c_tex, MEAN * c_flat, atol=0.01)
    # the grain scales colour only: what the oracle counts as seen (alpha) does not change
    from ega.vision_backends.oracle.backend import seen_geoms
    from ega.vision_backends.oracle.params import OracleParams

    np.testing.assert_array_equal(geom_colours(textured.model)[:, 3],
                                  geom_colours(flat.model)[:, 3])
    np.testing.assert_array_equal(seen_geoms(textured.model, OracleParams()),
                                  seen_geoms(flat.model, OracleParams()))
    # the grain shows in the image: neighbouring floor pixels differ (flat: only shading)
    def roughness(world) -> float:
        cap = world.capture()
        grey = cap.left.astype(float).mean(axis=2)
        floor = cap.segmentation == world.model.geom("floor").id
        both = floor[:, 1:] & floor[:, :-1]
        return float(np.abs(np.diff(grey, axis=1))[both].mean())

    assert roughness(textured) > 3.0 * roughness(flat)
    textured.close()
    flat.close()


def test_a_scene_file_names_its_look(tmp_path) -> None:
    from ega.sim.scene_file import parse_scene_file

    path = tmp_path / "s.toml"
    path.write_text('look = "flat"\n[[object]]\nlibrary = "cup"\nposition = [0.5, 0.0]\n')
    assert parse_scene_file(str(path), None).look == "flat"
    path.write_text('look = "shiny"\n')
    with pytest.raises(InputError, match=r"look.*expected one of textured, flat"):
        parse_scene_file(str(path), None)
    with pytest.raises(UnknownNameError):
        _world("shiny")
