"""Where the library's log records go: the application chooses (the ``ega`` command, a script),
and processes it starts (bench rounds) follow it through the environment."""

from __future__ import annotations

import logging
import os
import sys
from typing import Any

LEVEL_ENV = "EGA_LOG_LEVEL"
"""The environment variable a child process (a bench round) reads its log level from."""


class _Stderr(logging.StreamHandler):  # type: ignore[type-arg]
    """A handler writing to whatever ``sys.stderr`` is when a record comes (click's test
    runner swaps it)."""

    @property  # type: ignore[override]
    def stream(self) -> Any:
        return sys.stderr

    @stream.setter
    def stream(self, value: Any) -> None:
        pass


def show_logs(level: int, prefix: str = "") -> None:
    """Send the ``ega`` loggers' records and Python warnings at ``level`` and above to stderr
    as ``ega: LEVEL: [prefix] message`` lines, and pass the level on to child processes."""
    handler = _Stderr()
    tag = f"[{prefix}] " if prefix else ""
    handler.setFormatter(logging.Formatter(f"ega: %(levelname)s: {tag}%(message)s"))
    logging.captureWarnings(True)
    for name in ("ega", "py.warnings"):
        logger = logging.getLogger(name)
        logger.handlers[:] = [handler]
        logger.setLevel(level)
        logger.propagate = False
    os.environ[LEVEL_ENV] = logging.getLevelName(level)


def follow_parent(prefix: str) -> None:
    """In a child process: show logs at the level the parent chose (nothing if it chose
    none), each line tagged with ``prefix`` (e.g. the bench round)."""
    name = os.environ.get(LEVEL_ENV)
    level = logging.getLevelName(name) if name else None
    if isinstance(level, int):
        show_logs(level, prefix)
