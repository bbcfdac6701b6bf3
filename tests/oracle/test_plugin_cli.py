"""Registration, options, errors, and ``ega perceive`` → ``ega hypotheses`` on a box scene."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from click.testing import CliRunner

from ega.cli import cli
from ega.errors import EgaError, InputError
from ega.plugins.manager import get_plugin_manager
from ega.specs import Capture
from ega.vision_backends.oracle import OracleParams, make_backend
from ega.vision_backends.oracle.backend import OracleBackend
from ega.vision_backends.oracle.options import parse_options

HAS_SIM = importlib.util.find_spec("ega.sim") is not None


def test_registered_through_the_entry_point():
    spec = get_plugin_manager().vision_backends.get("oracle")
    backend = spec.factory()
    assert isinstance(backend, OracleBackend) and backend.name == "oracle"
    assert get_plugin_manager().plugins["oracle"].builtin


def test_options_from_strings():
    p = parse_options(OracleParams(), {"spacing": "0.004", "noise.depth_sigma": "0.003",
                                       "geom_groups": "0,1", "color_source": "model"})
    assert p.spacing == 0.004 and p.geom_groups == (0, 1) and p.color_source == "model"
    assert p.noise is not None and p.noise.depth_sigma == 0.003
    assert parse_options(p, {"noise": "off"}).noise is None
    assert parse_options(OracleParams(), {"noise": "on"}).noise is not None
    with pytest.raises(InputError, match="valid: .*spacing"):
        parse_options(OracleParams(), {"spcing": "1"})
    with pytest.raises(InputError, match="spacing"):
        parse_options(OracleParams(), {"spacing": "-1"})
    with pytest.raises(InputError, match="cannot read"):
        parse_options(OracleParams(), {"spacing": "wide"})


def test_needs_a_simulator_capture(box_world):
    cap = box_world[2]
    real = Capture(cap.left, cap.right, cap.calibration)
    with pytest.raises(EgaError, match="simulator capture"):
        make_backend().perceive(real)


def test_depth_visibility_agrees_with_ray_visibility(box_world, box_prims):
    depth = make_backend(OracleParams(visibility="depth")).perceive(box_world[2])
    # same geometry; the depth test may lose a few samples at grazing outlines
    assert len(depth) >= 0.9 * len(box_prims)
    d = np.linalg.norm(depth.position[:, None] - box_prims.position[None], axis=2).min(axis=1)
    assert d.max() < 1e-9


def test_model_colours_have_no_shading(box_world, box_prims):
    flat = make_backend(OracleParams(color_source="model")).perceive(box_world[2])
    colours = np.vstack([flat.color_left, flat.color_right])
    exact_red = np.all(np.isclose(colours, [0.8, 0.1, 0.1], atol=1e-6), axis=1)
    exact_grey = np.all(np.isclose(colours, [0.6, 0.6, 0.6], atol=1e-6), axis=1)
    # every side patch shows the box's rgba or the floor's, except the few that straddle both
    assert (exact_red | exact_grey).mean() > 0.95
    assert exact_red.sum() > len(flat) // 2 and exact_grey.sum() > 10


def test_perceive_needs_an_input(tmp_path):
    result = CliRunner().invoke(cli, ["perceive", "--out", str(tmp_path / "x.json")])
    assert result.exit_code == 2 and "--scene" in result.output


@pytest.mark.skipif(not HAS_SIM, reason="ega.sim not available")
def test_perceive_then_hypotheses_on_a_box(tmp_path):
    out = tmp_path / "box.json"
    runner = CliRunner()
    result = runner.invoke(cli, ["perceive", "--scene", "single:box_large", "--backend",
                                 "oracle", "--out", str(out), "--seed", "0"])
    assert result.exit_code == 0, result.output
    assert "primitives in" in result.output and "time [s]" in result.output
    assert json.loads(out.read_text())["format"] == "ega.primitives/1"
    result = runner.invoke(cli, ["hypotheses", str(out), "--max-aperture", "0.068", "--json"])
    assert result.exit_code == 0, result.output
    hyps = json.loads(result.output)["hypotheses"]
    ega1 = [h for h in hyps if h["ega"] == 1]
    assert ega1, "no EGA 1"
    # the best EGA 1 encompasses the box top (box_large is 100 mm tall), from above
    tcp = np.asarray(ega1[0]["tcp"])
    assert abs(tcp[2, 3] - 0.10) < 0.005
    assert tcp[:3, 2] @ [0, 0, -1] > 0.99


def test_a_scene_without_edges_gives_an_empty_set():
    from .worlds import build, capture

    model, data = build("")
    prims = make_backend().perceive(capture(model, data))
    assert len(prims) == 0 and prims.contour_count == 0
