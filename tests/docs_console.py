"""The console blocks of the docs: commands (``$ ...``) and the output the page shows for them.

A fenced block whose first line starts with ``$ `` is a console block: each ``$`` line is a
command (a trailing ``\\`` continues it), the lines after it, up to the next ``$``, are what it
prints. An HTML comment right before the fence says how the block is checked:

- none: run in the default test run;
- ``<!-- check: slow -->``: run with ``pytest -m slow`` (a benchmark, minutes);
- ``<!-- check: needs DIST -->``: run in the default test run when the distribution DIST is
  installed (a third-party example such as ``ega-panda``), skipped otherwise;
- ``<!-- check: by tests/PATH.py -->``: run by that test, which builds the block's input
  files (the test must name the page);
- ``<!-- check: recorded -->``: not run; a record of a run at a commit the text names (the
  benchmark tables of docs/bench.md). ``<!-- check: recorded from here -->`` marks every block
  after it on the page.

A shown line must appear among the printed lines; a line that carries measured times is
compared with its numbers masked (the layout and the words must match, not the seconds), and
so is the last number of a table's rows whose last column is a rate (``att/min``). A line
``...`` stands for printed lines the page leaves out. A command must exit 0, unless the page
shows it printing an ``ega: error:`` line: then it must fail.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

FENCE = re.compile(r"^```[\w-]*\s*$")
MARK = re.compile(r"^<!--\s*check:\s*(slow|recorded|recorded from here|needs [\w.-]+|"
                  r"by [\w./-]+)\s*-->\s*$")
TIMED = ("time [s]", " [s]: ", " ms", "[ms]", "attempts/min", "wall ",
         "from the images to the chosen",
         "takes ", " s)", " s (", "rounds/min")
"""Words of lines that carry measured times (compared with the numbers masked)."""
NUMBER = re.compile(r"\d+(?:[.,]\d+)*")


@dataclass
class Command:
    """One ``$`` command and the output lines shown under it."""

    line: int
    text: str
    shown: list[str] = field(default_factory=list)


@dataclass
class Block:
    """One console block of a page."""

    page: Path
    line: int
    mode: str  # "run", "slow", "by" or "recorded"
    commands: list[Command]
    needs: str = ""
    """A distribution that must be installed for the block to run."""
    by: str = ""
    """The test that runs the block instead (mode ``by``)."""

    @property
    def where(self) -> str:
        return f"{self.page.name}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """The console blocks of a markdown page, in order."""
    lines = page.read_text(encoding="utf-8").splitlines()
    out: list[Block] = []
    mode_next, rest, needs, by = "run", "run", "", ""
    i = 0
    while i < len(lines):
        mark = MARK.match(lines[i].strip())
        if mark:
            word = mark.group(1)
            if word == "recorded from here":
                rest = "recorded"
            elif word.startswith("needs "):
                needs = word.split()[1]
            elif word.startswith("by "):
                mode_next, by = "by", word.split()[1]
            else:
                mode_next = word
            i += 1
            continue
        if not FENCE.match(lines[i]):
            if lines[i].strip():
                mode_next, needs = rest, ""
            i += 1
            continue
        start = i
        i += 1
        body: list[tuple[int, str]] = []
        while i < len(lines) and not lines[i].startswith("```"):
            body.append((i + 1, lines[i]))
            i += 1
        i += 1
        mode, mode_next = (mode_next if mode_next != "run" else rest), rest
        if body and body[0][1].startswith("$ "):
            out.append(Block(page, start + 1, mode, _commands(body), needs,
                             by if mode == "by" else ""))
        needs, by = "", ""
    return out


def _commands(body: list[tuple[int, str]]) -> list[Command]:
    commands: list[Command] = []
    continued = False
    for number, text in body:
        if continued:
            commands[-1].text += "\n" + text
            continued = text.endswith("\\")
        elif text.startswith("$ "):
            commands.append(Command(number, text[2:]))
            continued = text.endswith("\\")
        else:
            commands[-1].shown.append(text)
    return commands


def _masked(line: str) -> str:
    return NUMBER.sub("#", line.rstrip())


TIMED_COLUMN = ("att/min",)
"""Headers of a table's last column that holds a rate: its rows compare without it."""


def _without_last_number(line: str) -> str:
    # with the spaces before it: a right-aligned rate of another width (9.5, 10.2) shifts them
    return re.sub(r"\s*\d+(?:\.\d+)?\s*$", " #", line.rstrip())


def missing(shown: list[str], printed: str) -> list[str]:
    """The shown lines that the printed text does not contain (timed lines: numbers masked;
    rows of a table whose last column is a rate: that number masked)."""
    lines = {line.rstrip() for line in printed.splitlines()}
    masked = {_masked(line) for line in lines}
    rate_table = any(line.rstrip().endswith(TIMED_COLUMN) for line in shown)
    last = {_without_last_number(line) for line in lines} if rate_table else set()
    out = []
    for line in shown:
        text = line.rstrip()
        if not text.strip() or text.strip() in ("...", "…") or text in lines:
            continue
        if any(word in text for word in TIMED) and _masked(text) in masked:
            continue
        if rate_table and _without_last_number(text) in last:
            continue
        out.append(line)
    return out
