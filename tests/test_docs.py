"""The documentation keeps up with the code (after datasette's hook-documentation test)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

from ega.plugins import hookspecs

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

    from ega.geometry.params import EgaParams, RelationParams

    source = inspect.getsource(inspect.getmodule(EgaParams))
    for cls in (RelationParams, EgaParams):
        for f in fields(cls):
            pattern = rf"{f.name}: [^\n]+\n\s+\"\"\"[^\"]+"
            assert re.search(pattern, source), f"{cls.__name__}.{f.name} has no docstring"


def test_memory_schema_doc_is_current():
    from ega.behaviour.memory import SCHEMA

    assert SCHEMA.strip() in (DOCS / "memory.md").read_text(), (
        "docs/memory.md shows an old schema; paste ega.behaviour.memory.SCHEMA into it")


# --- the docs index and relative links ------------------------------------------------------

_FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)
_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _prose(path: Path) -> str:
    """A page without its fenced code blocks and inline code (links there are not links)."""
    return re.sub(r"`[^`\n]*`", "", _FENCE.sub("", path.read_text()))


def _anchors(path: Path) -> set[str]:
    """GitHub-style anchors of a page's headings."""
    out = set()
    for line in _FENCE.sub("", path.read_text()).splitlines():
        m = re.match(r"#{1,6}\s+(.*)", line)
        if m:
            text = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower())
            out.add(text.replace(" ", "-"))
    return out


def _relative_links(page: Path) -> list[str]:
    return [t for t in _LINK.findall(_prose(page))
            if not re.match(r"[a-z][a-z0-9+.-]*:", t)]  # http:, https:, mailto:


def test_every_docs_page_is_linked_from_the_index():
    index = DOCS / "index.md"
    assert index.is_file(), "docs/index.md is missing"
    linked = {t.split("#")[0] for t in _relative_links(index)}
    missing = [p.name for p in sorted(DOCS.glob("*.md")) if p.name != "index.md"
               and p.name not in linked]
    assert missing == [], f"docs/index.md does not link {missing}"


@pytest.mark.parametrize("page", sorted(p.name for p in DOCS.glob("*.md")))
def test_every_relative_link_in_the_docs_resolves(page):
    path = DOCS / page
    broken = []
    for target in _relative_links(path):
        file, _, anchor = target.partition("#")
        dest = (path.parent / file).resolve() if file else path
        if not dest.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            broken.append(f"{target} (no heading #{anchor} in {dest.name})")
    assert broken == [], f"docs/{page}: broken links {broken}"
