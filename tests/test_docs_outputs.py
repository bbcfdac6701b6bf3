"""Every output the docs show is what its command prints today: each page's console blocks
(``$ command`` and the lines under it, :mod:`docs_console`) are run in order in a fresh
directory, and every shown line must be among the printed ones (timed lines: numbers masked).
Benchmarks run with ``-m slow``; recorded benchmark tables are not run (docs/bench.md)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.docs_console import Block, blocks, missing

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([*ROOT.glob("docs/*.md"), ROOT / "README.md"])
LINKED = ("benchmarks", "campaigns", "examples", "tests")
"""Repository folders the documented commands use, linked into the run directory."""
SEP = "@@ega-docs-command"
"""Printed after each command, with its index and exit status, to split the page's output."""


def _all() -> list[Block]:
    return [b for page in PAGES for b in blocks(page)]


def _pages(mode: str) -> list[Path]:
    return sorted({b.page for b in _all() if b.mode == mode})


def _run_page(page: Path, mode: str, cwd: Path) -> list[str]:
    """Run the page's blocks of ``mode`` in order in one bash (variables carry over, as in a
    terminal), with a fresh cache directory; the problems found, one line each."""
    for name in LINKED:
        (cwd / name).symlink_to(ROOT / name)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}"
                                 f"{os.environ.get('PATH', '')}",
           "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "COLUMNS": "200",
           "EGA_CACHE_DIR": str(cwd / ".cache")}
    commands = []
    for block in blocks(page):
        if block.mode != mode:
            continue
        if block.needs and not _installed(block.needs):
            continue  # CI runs the page again once it has installed the example
        commands += block.commands
    script = "".join(f"{c.text}\necho \"{SEP} {i} $?\"\n" for i, c in enumerate(commands))
    res = subprocess.run(["bash", "-c", script], cwd=cwd, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, timeout=1800)
    parts = re.split(rf"^{SEP} (\d+) (\d+)$\n?", res.stdout, flags=re.M)
    printed = {int(parts[i + 1]): (parts[i], int(parts[i + 2]))
               for i in range(0, len(parts) - 2, 3)}
    problems = []
    for i, command in enumerate(commands):
        where = f"{page.name}:{command.line}: `{command.text}`"
        if i not in printed:
            problems.append(f"{where} did not run (the page's shell stopped before it)")
            continue
        out, code = printed[i]
        fails = any(line.startswith("ega: error:") for line in command.shown)
        if (code != 0) != fails:
            problems.append(f"{where} exited {code}: {out.strip()[-600:]}")
            continue
        problems += [f"{where} no longer prints {line!r}" for line in missing(command.shown, out)]
    return problems


def _installed(distribution: str) -> bool:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import distribution as find

    try:
        find(distribution)
    except PackageNotFoundError:
        return False
    return True


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("page", _pages("run"), ids=lambda p: p.name)
def test_the_page_shows_what_its_commands_print(page, tmp_path):
    assert _run_page(page, "run", tmp_path) == []


@pytest.mark.slow
@pytest.mark.parametrize("page", _pages("slow"), ids=lambda p: p.name)
def test_the_page_shows_what_its_benchmarks_print(page, tmp_path):
    assert _run_page(page, "slow", tmp_path) == []


def test_the_pages_show_their_outputs_as_console_blocks():
    """The pages whose shown outputs are checked, so a page that loses its blocks (or a new
    page that shows output without ``$``) is noticed."""
    checked = {b.page.name for b in _all() if b.mode != "recorded" and
               any(c.shown for c in b.commands)}
    assert {"getting-started.md", "stereo.md", "scenes.md", "adding-an-embodiment.md"} <= checked


def test_blocks_checked_elsewhere_name_a_test_that_reads_the_page():
    for block in (b for b in _all() if b.mode == "by"):
        test = ROOT / block.by
        assert test.is_file(), f"{block.where}: {block.by} does not exist"
        assert block.page.name in test.read_text(), f"{block.by} does not read {block.page.name}"


def test_the_readme_starts_with_the_two_setup_commands():
    """The README's first block: install and run the main job, then the tests (in that
    order); getting-started shows the same two."""
    text = (ROOT / "README.md").read_text()
    first = text.split("```")[1].strip().splitlines()
    assert len(first) == 2 and first[0].startswith('pip install -e ".[dev]" && ega run ')
    assert first[1] == "pytest"
    assert "\n".join(first) in (ROOT / "docs" / "getting-started.md").read_text()
