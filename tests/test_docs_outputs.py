"""The outputs docs/getting-started.md shows are what its commands print today (timings aside):
run the commands and find every line of each shown block in what they printed."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.cli import cli

PAGE = Path(__file__).resolve().parents[1] / "docs" / "getting-started.md"
TIMED = ("time [s]:", "from the images to the chosen grasp:")
"""Lines that carry measured times: they change from run to run."""


def _blocks() -> list[list[str]]:
    return [b.strip("\n").splitlines() for b in re.findall(r"```\n(.*?)```", PAGE.read_text(),
                                                            flags=re.S)]


def _block_after(command: str) -> list[str]:
    """The first output block after the block that holds ``command``."""
    blocks = _blocks()
    at = next(i for i, b in enumerate(blocks) if any(command in line for line in b))
    return blocks[at + 1]


def _run(*commands: str) -> str:
    out = []
    for command in commands:
        res = CliRunner().invoke(cli, shlex.split(command)[1:])
        assert res.exit_code == 0, (command, res.output)
        out.append(res.output)
    return "\n".join(out)


def _missing(shown: list[str], printed: str) -> list[str]:
    lines = {line.rstrip() for line in printed.splitlines()}
    return [line for line in shown
            if line.strip() and not line.startswith(TIMED) and line.rstrip() not in lines]


def test_the_first_look_prints_what_the_page_shows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    printed = _run("ega perceive --scene default --backend oracle --out scene.json",
                   "ega hypotheses scene.json --embodiment rx60_parallel")
    shown = _block_after("ega perceive --scene default --backend oracle --out scene.json")
    assert len(shown) >= 4
    assert _missing(shown, printed) == []


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_the_first_run_prints_the_summary_the_page_shows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    command = "ega run --embodiment rx60_parallel --backend oracle --attempts 3"
    printed = _run(command)
    shown = _block_after(command)
    assert any(line.startswith("objects ") for line in shown)
    assert _missing(shown, printed) == []
