"""Shared pieces of the property tests over bad input files (hypothesis)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from ega.errors import InputError


def damaged(data: st.DataObject, original: bytes, max_flips: int = 6, min_flips: int = 0
            ) -> bytes:
    """``original``, perhaps truncated, with some bytes overwritten (drawn from ``data``)."""
    b = bytearray(original)
    if data.draw(st.booleans()):
        b = b[:data.draw(st.integers(0, len(b) - 1))]
    for _ in range(data.draw(st.integers(min_flips, max_flips))):
        if b:
            b[data.draw(st.integers(0, len(b) - 1))] = data.draw(st.integers(0, 255))
    return bytes(b)


def one_line(exc: Exception) -> str:
    """The error's text, asserted to be one short line."""
    text = str(exc)
    assert "\n" not in text and len(text) < 400, text
    return text


def reads_or_one_line(read: Callable[[Path], Any], path: Path) -> Any:
    """``read(path)``, or None after asserting that it failed with one InputError line naming
    the file; either way the file is unchanged."""
    before = path.read_bytes()
    try:
        return read(path)
    except InputError as exc:
        assert path.name in one_line(exc)
        return None
    finally:
        assert path.read_bytes() == before
