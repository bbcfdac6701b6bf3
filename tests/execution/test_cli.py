"""``ega embodiments``, ``ega grasp-test`` and ``ega hypotheses --embodiment``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.cli import cli

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "box_top.json"


def test_embodiments_lists_capabilities_in_text_and_json():
    res = CliRunner().invoke(cli, ["embodiments"])
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.output.splitlines() if ln.startswith("rx60_parallel"))
    caps = res.output.splitlines()[res.output.splitlines().index(line) + 1]
    assert "EGA 1,2,3,4" in caps and "aperture 0–68 mm" in caps and "grasp depth 20 mm" in caps
    assert "approach 100 mm" in caps and "pinch 30 mm" in caps
    rows = json.loads(CliRunner().invoke(cli, ["embodiments", "--json"]).output)["embodiments"]
    rx = next(r for r in rows if r["name"] == "rx60_parallel")
    assert rx["capabilities"] == {"ega_types": [1, 2, 3, 4], "max_aperture": 0.068,
                                  "pinch_aperture": 0.03, "grasp_depth": 0.02,
                                  "approach_distance": 0.1, "symmetric": True}


def test_grasp_test_prints_outcome_truth_and_phase_timings():
    res = CliRunner().invoke(cli, ["grasp-test", "--embodiment", "rx60_parallel", "--strict"])
    assert res.exit_code == 0, res.output
    assert "sensed:       successful" in res.output
    assert "ground truth: held; lifted box_small" in res.output
    assert "phases [s]:   to_approach" in res.output and "carry" in res.output


def test_grasp_test_json_for_another_object_and_seed():
    res = CliRunner().invoke(cli, ["grasp-test", "--embodiment", "rx60_parallel", "--object",
                                   "can", "--seed", "4", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["format"] == "ega.grasp-test/1" and doc["object"] == "can"
    att = doc["attempt"]
    assert att["label"] == "successful" and att["ground_truth"]["truth"] == "held"
    assert set(att["timings"]) >= {"to_approach", "approach", "close", "lift", "hold"}


@pytest.mark.parametrize("seed", [0, 3])
def test_grasp_test_pinches_a_mugs_rim_away_from_its_handle(seed: int):
    """The mug is wider than the hand, so it gets the rim pinch; with the rim's radius taken
    from the bounding box (handle included) the fingers came down on the handle (collision)."""
    res = CliRunner().invoke(cli, ["grasp-test", "--embodiment", "rx60_parallel", "--object",
                                   "mug", "--seed", str(seed), "--strict"])
    assert res.exit_code == 0, res.output
    assert "rim pinch (EGA 3)" in res.output and "ground truth: held; lifted mug" in res.output


def test_grasp_test_bad_names_are_one_line_errors():
    for args in (["--embodiment", "nope"], ["--embodiment", "rx60_parallel", "--object", "x"]):
        res = CliRunner().invoke(cli, ["grasp-test", *args])
        assert res.exit_code == 2, res.output
        assert len(res.output.strip().splitlines()) == 1 and "valid:" in res.output


def test_hypotheses_are_realised_on_the_embodiment():
    res = CliRunner().invoke(cli, ["hypotheses", str(EXAMPLE), "--embodiment", "rx60_parallel",
                                   "--json"])
    assert res.exit_code == 0, res.output
    hyps = json.loads(res.output)["hypotheses"]
    assert {h["ega"] for h in hyps} == {1, 2, 3, 4}
    assert all(0.0 <= h["aperture"] <= 0.068 for h in hyps)
    # the hand's grasp depth reaches the generator: every EGA 1 also drawn back twice
    from dataclasses import replace

    from ega.geometry.hypotheses import generate
    from ega.geometry.params import EgaParams
    from ega.io.primitives_file import read_primitives
    from ega.plugins.manager import get_plugin_manager

    caps = get_plugin_manager().embodiments.get("rx60_parallel").factory().capabilities
    deep = generate(read_primitives(EXAMPLE),
                    ega_params=replace(EgaParams.for_hand(caps), encompass_lifts=())).oppositions
    ega1 = sum(h["ega"] == 1 for h in hyps)
    assert ega1 == 3 * int((deep.ega == 1).sum()) > 0
    text = CliRunner().invoke(cli, ["hypotheses", str(EXAMPLE), "--embodiment",
                                    "rx60_parallel"])
    assert text.exit_code == 0 and f"hypotheses: {len(hyps)}" in text.output
    bad = CliRunner().invoke(cli, ["hypotheses", str(EXAMPLE), "--embodiment", "nope"])
    assert bad.exit_code == 2 and "valid:" in bad.output
