"""Helpers that fake installed plugin distributions (a ``*.dist-info`` on a temporary path)."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path


def make_distribution(root: Path, dist: str, plugins: dict[str, str],
                      version: str = "1.0") -> None:
    """Write modules and a dist-info so that ``importlib.metadata`` finds entry points.

    Args:
        root: a directory that will be put on ``sys.path``.
        dist: distribution name.
        plugins: entry-point name -> module source (the module is named ``<name>_plugin``).
    """
    info = root / f"{dist.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: {version}\n")
    lines = ["[ega]"]
    for name, source in plugins.items():
        (root / f"{name}_plugin.py").write_text(textwrap.dedent(source))
        lines.append(f"{name} = {name}_plugin")
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")


def forget_modules(prefix_names: list[str]) -> None:
    """Drop fake plugin modules from ``sys.modules`` so the next test imports them afresh."""
    for name in prefix_names:
        sys.modules.pop(f"{name}_plugin", None)


EMBODIMENT_PLUGIN = """
    from ega import hookimpl
    from ega.specs import EmbodimentSpec, GraspCapabilities

    class Bot:
        name = "{name}"
        capabilities = GraspCapabilities(frozenset({{1, 3}}), 0.05, 0.02, 0.01, 0.1)
        def realise(self, oppositions):
            return oppositions.take(oppositions.ega != 2)

    @hookimpl
    def ega_register_embodiments(register):
        register.add(EmbodimentSpec("{name}", "a fake robot", Bot))
"""
