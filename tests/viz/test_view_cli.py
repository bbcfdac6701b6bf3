"""``ega view``: scene specs and primitives files to a static page; one-line errors."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import umsgpack
from click.testing import CliRunner

from ega.cli import cli
from ega.geometry.synthetic import box_top
from ega.io.primitives_file import write_primitives
from ega.viz.colors import VERDICT_COLORS


def commands_of(page: Path) -> list[dict]:
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)',
                       page.read_text(encoding="utf-8"))
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_scene_with_an_embodiment_to_html(tmp_path: Path) -> None:
    out = tmp_path / "view.html"
    result = CliRunner().invoke(cli, ["view", "default", "--embodiment", "rx60_parallel",
                                      "--html", str(out), "--max-hypotheses", "0",
                                      "--backend", "oracle"])
    assert result.exit_code == 0, result.output
    assert "scene default: 4 objects" in result.output and "accepted" in result.output
    cmds = commands_of(out)
    paths = {c["path"] for c in cmds if c["type"] == "set_object"}
    for name in ("cup", "box_medium", "can", "bowl"):
        assert f"/ega/objects/{name}/g0" in paths
    assert any(p.startswith("/ega/robot/") for p in paths)
    assert {"/ega/primitives", "/ega/contours", "/ega/cameras/left"} <= paths
    glyphs = [c for c in cmds if c["path"].startswith("/ega/hypotheses/")]
    n = int(re.search(r"(\d+) hypotheses", result.output).group(1))
    assert len(glyphs) == n  # --max-hypotheses 0: all of them
    colours = np.array([np.frombuffer(c["object"]["geometries"][0]["data"]["attributes"]
                                      ["color"]["array"].data, np.float32)[:3] for c in glyphs])
    green = np.all(np.abs(colours - VERDICT_COLORS["accepted"]) < 1e-6, axis=1)
    assert green.sum() == int(re.search(r"accepted (\d+)", result.output).group(1))


def test_primitives_file_shows_primitives_contours_and_hypotheses_only(tmp_path: Path) -> None:
    path = tmp_path / "box.json"
    write_primitives(path, box_top())
    out = tmp_path / "box.html"
    result = CliRunner().invoke(cli, ["view", str(path), "--html", str(out)])
    assert result.exit_code == 0, result.output
    paths = {c["path"] for c in commands_of(out) if c["type"] == "set_object"}
    assert {"/ega/primitives", "/ega/contours", "/ega/hypotheses/0"} <= paths
    assert not any(p.startswith(("/ega/objects", "/ega/robot", "/ega/floor")) for p in paths)


def test_unknown_names_are_one_line_errors(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["view", "default", "--embodiment", "nope", "--html",
                                      str(tmp_path / "x.html")])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        line for line in result.output.strip().splitlines() if "rx60_parallel" in line]
    result = CliRunner().invoke(cli, ["view", "default", "--backend", "nope", "--html",
                                      str(tmp_path / "x.html")])
    assert result.exit_code == 2 and "oracle" in result.output
