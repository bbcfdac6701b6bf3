"""The documentation keeps up with the code (after datasette's hook-documentation test)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

from ega import hookspecs

DOCS = Path(__file__).resolve().parents[1] / "docs"
HOOKS = [n for n in dir(hookspecs) if n.startswith("ega_")]


@pytest.mark.parametrize("hook", HOOKS)
def test_every_hook_is_documented_with_its_exact_signature(hook):
    text = (DOCS / "plugin-hooks.md").read_text()
    args = ", ".join(inspect.signature(getattr(hookspecs, hook)).parameters)
    assert re.search(rf"^## {re.escape(hook)}\({re.escape(args)}\)$", text, re.MULTILINE), (
        f"docs/plugin-hooks.md needs a heading '## {hook}({args})'"
    )


def test_every_parameter_is_documented():
    from dataclasses import fields

    from ega.params import EgaParams, RelationParams

    source = inspect.getsource(inspect.getmodule(EgaParams))
    for cls in (RelationParams, EgaParams):
        for f in fields(cls):
            pattern = rf"{f.name}: [^\n]+\n\s+\"\"\"[^\"]+"
            assert re.search(pattern, source), f"{cls.__name__}.{f.name} has no docstring"


def test_memory_schema_doc_is_current():
    from ega.memory import SCHEMA

    assert SCHEMA.strip() in (DOCS / "memory.md").read_text(), (
        "docs/memory.md shows an old schema; paste ega.memory.SCHEMA into it")
