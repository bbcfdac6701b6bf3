"""The primitives file, ``ega hypotheses`` and its errors, end to end through the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from click.testing import CliRunner

from ega.cli import cli
from ega.errors import InputError
from ega.geometry.synthetic import box_top, random_boxes
from ega.io.primitives_file import primitives_to_dict, read_primitives, write_primitives

SCHEMAS = Path(__file__).resolve().parents[1] / "docs" / "schemas"


def schema(name: str) -> dict:
    return json.loads((SCHEMAS / f"{name}.json").read_text())


@pytest.fixture
def box_file(tmp_path) -> Path:
    path = tmp_path / "box.json"
    write_primitives(path, box_top())
    return path


def test_written_file_validates_against_the_schema_and_round_trips(box_file):
    data = json.loads(box_file.read_text())
    jsonschema.validate(data, schema("ega.primitives-1"))
    prims = read_primitives(box_file)
    original = box_top()
    np.testing.assert_allclose(prims.position, original.position)
    np.testing.assert_allclose(prims.color_left, original.color_left)
    assert [c.tolist() for c in prims.contours] == [c.tolist() for c in original.contours]


def test_direction_is_normalised_on_read(tmp_path):
    data = primitives_to_dict(box_top())
    data["primitives"][0]["direction"] = [3.0, 0.0, 0.0]
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    np.testing.assert_allclose(read_primitives(path).direction[0], [1, 0, 0])


def corrupt(tmp_path, edit) -> Path:
    data = primitives_to_dict(box_top())
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data).replace('"__NaN__"', "NaN"))
    return path


BAD_INPUTS = {
    "wrong format": (lambda d: d.update(format="ega.primitives/0"), "format"),
    "NaN position": (lambda d: d["primitives"][2].update(position=[0, "__NaN__", 0]),
                     "file"),
    "zero direction": (lambda d: d["primitives"][4].update(direction=[0, 0, 0]),
                       "primitives[4].direction"),
    "short direction": (lambda d: d["primitives"][1].update(direction=[1, 0]),
                        "primitives[1].direction"),
    "contour out of range": (lambda d: d["contours"][1].append(999), "contours[1]"),
    "missing camera": (lambda d: d.pop("camera"), "camera"),
    "colour outside [0, 1]": (lambda d: d["primitives"][0].update(color_left=[2, 0, 0]),
                              "primitives[0].color_left"),
    "missing colour": (lambda d: d["primitives"][3].pop("color_right"),
                       "primitives[3].color_right"),
}


@pytest.mark.parametrize("case", BAD_INPUTS)
def test_bad_input_names_the_file_and_the_field(tmp_path, case):
    edit, field = BAD_INPUTS[case]
    path = corrupt(tmp_path, edit)
    with pytest.raises(InputError) as err:
        read_primitives(path)
    assert err.value.field == field and str(path) in str(err.value)
    result = CliRunner().invoke(cli, ["hypotheses", str(path)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ega: error: ") and field in lines[0]


def test_missing_file_is_exit_2(tmp_path):
    result = CliRunner().invoke(cli, ["hypotheses", str(tmp_path / "nope.json")])
    assert result.exit_code == 2 and "does not exist" in result.stderr


def test_hypotheses_json_output(box_file):
    result = CliRunner().invoke(cli, ["hypotheses", str(box_file), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    jsonschema.validate(data, schema("ega.hypotheses-1"))
    assert data["counts"] == {"primitives": 40, "contours": 4, "contour_pairs": 6,
                              "similar_pairs": 2, "hypotheses": 60}
    scores = [h["score"] for h in data["hypotheses"]]
    assert scores == sorted(scores, reverse=True)
    best = data["hypotheses"][0]
    assert best["score"] == pytest.approx(1.0)  # straight down first
    T = np.array(best["tcp"])
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)


def test_max_aperture_option_changes_ega1(box_file):
    narrow = json.loads(CliRunner().invoke(
        cli, ["hypotheses", str(box_file), "--json", "--max-aperture", "0.04"]).stdout)
    assert not any(h["ega"] in (1, 2) for h in narrow["hypotheses"])
    pinch = json.loads(CliRunner().invoke(
        cli, ["hypotheses", str(box_file), "--json", "--pinch-aperture", "0.011"]).stdout)
    assert {h["aperture"] for h in pinch["hypotheses"] if h["ega"] in (3, 4)} == {0.011}


def test_embodiment_and_max_aperture_exclude_each_other(box_file):
    result = CliRunner().invoke(cli, ["hypotheses", str(box_file), "--embodiment", "x",
                                      "--max-aperture", "0.05"])
    assert result.exit_code == 2


def test_unknown_embodiment_lists_the_valid_ones(box_file):
    result = CliRunner().invoke(cli, ["hypotheses", str(box_file), "--embodiment", "nobot"])
    assert result.exit_code == 2 and "unknown embodiment 'nobot'; valid:" in result.stderr


def test_random_ranker_is_seeded(box_file):
    runs = [json.loads(CliRunner().invoke(cli, ["hypotheses", str(box_file), "--json",
                                                "--ranker", "random", "--seed", "4"]).stdout)
            for _ in range(2)]
    assert runs[0] == runs[1]


def test_text_output_is_a_table(box_file):
    result = CliRunner().invoke(cli, ["hypotheses", str(box_file), "--limit", "3"])
    assert result.exit_code == 0
    assert "similar_pairs: 2" in result.stdout and "... 57 more" in result.stdout


def test_help_is_fast():
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "ega.cli", "--help"], check=True, capture_output=True)
    assert time.perf_counter() - start < 1.0


def test_large_file_end_to_end(tmp_path):
    path = tmp_path / "big.json"
    write_primitives(path, random_boxes(50, 10))
    result = CliRunner().invoke(cli, ["hypotheses", str(path), "--json"])
    counts = json.loads(result.stdout)["counts"]
    assert counts["primitives"] == 2000 and counts["contours"] == 200
    assert counts["similar_pairs"] > 0


def test_verbosity_chooses_what_the_library_logs_show(tmp_path):
    """The library logs (``logging``); ``ega -v`` shows its steps, ``-q`` only errors."""
    import logging

    from ega.cli import show_logs

    def run(*flags: str) -> str:
        result = CliRunner().invoke(cli, [*flags, "hypotheses", str(tmp_path / "none.json")])
        assert result.exit_code == 2  # the file is missing: the error shows at any level
        return result.stderr

    assert "ega: error:" in run("-q") and "ega: error:" in run("-v")
    show_logs(logging.INFO)
    try:
        logger = logging.getLogger("ega.behaviour.loop")
        assert logger.isEnabledFor(logging.INFO) and not logger.isEnabledFor(logging.DEBUG)
        show_logs(logging.ERROR)
        assert not logger.isEnabledFor(logging.WARNING)
        assert logging.getLogger("py.warnings").level == logging.ERROR  # warnings hidden too
    finally:
        show_logs(logging.WARNING)


def test_bench_rounds_log_at_the_level_the_command_chose(tmp_path):
    """A bench round runs in a process of its own; ``ega -v bench`` shows its log lines,
    tagged with the round, and plain ``ega bench`` does not."""
    import os

    from ega.logs import LEVEL_ENV

    args = ["bench", "single", "--embodiment", "rx60_parallel", "--objects", "box_small",
            "--rounds", "1", "--attempts", "1", "--backend", "oracle"]
    env = {k: v for k, v in os.environ.items() if k != LEVEL_ENV}

    def ega(*extra: str) -> str:
        res = subprocess.run([sys.executable, "-m", "ega.cli", *extra], env=env,
                             capture_output=True, text=True, timeout=300, cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        return res.stderr

    loud = ega("-v", *args, "--out", "a")
    quiet = ega(*args, "--out", "b")
    tag = "ega: INFO: [round 1 single:box_small@0] "
    assert f"{tag}attempt 1: EGA " in loud and f"{tag}run ends: " in loud
    assert "ega: INFO:" not in quiet
