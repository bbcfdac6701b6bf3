"""Numbers as model-file text (:class:`NumberFormat`) and a generator script's ``main``
(:func:`write_or_check`)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

AttrValue = str | float | Iterable[float]
"""An XML attribute value: text as it is, a number, or numbers separated by spaces."""


@dataclass(frozen=True)
class NumberFormat:
    """How numbers are written: ``digits`` significant digits (``%g``); |x| < 1e-12 as 0."""

    digits: int = 6

    def num(self, x: float) -> str:
        """One number."""
        return f"{x:.{self.digits}g}" if abs(x) >= 1e-12 else "0"

    def vec(self, xs: Iterable[float]) -> str:
        """Numbers separated by spaces."""
        return " ".join(self.num(float(x)) for x in xs)

    def attrs(self, attrs: Mapping[str, AttrValue]) -> str:
        """`` key="value"`` for each attribute, in order (each with a leading space)."""
        out = []
        for key, value in attrs.items():
            if isinstance(value, str):
                text = value
            elif isinstance(value, Iterable):
                text = self.vec(value)
            else:
                text = self.num(float(value))
            out.append(f' {key}="{text}"')
        return "".join(out)


def write_or_check(outputs: Mapping[Path, str], argv: Sequence[str] | None = None, *,
                   description: str = "Write the generated model files.") -> int:
    """A model generator's ``main``: write each file of ``outputs`` (path -> text), or with
    ``--check`` print ``stale: PATH`` on stderr for each that differs and return 1."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--check", action="store_true", help="exit 1 if a file is stale")
    args = ap.parse_args(argv)
    stale = [p for p, text in outputs.items() if not p.exists() or p.read_text() != text]
    if args.check:
        for p in stale:
            print(f"stale: {p}", file=sys.stderr)
        return 1 if stale else 0
    for p, text in outputs.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        print(f"wrote {p}")
    return 0
