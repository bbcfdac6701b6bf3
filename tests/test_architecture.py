"""The shape of the code: the import contracts of docs/architecture.md ([tool.importlinter] in
pyproject.toml) and the plugin API ``ega.api``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_hold():
    """Layers import only those below them; the built-in plugins are independent, reached by
    the core only through entry points and importing ega only through ``ega.api``; MuJoCo
    stays in the simulator's layers."""
    lint = Path(sys.executable).parent / "lint-imports"
    out = subprocess.run([str(lint), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
                         cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "5 kept, 0 broken" in out.stdout


def test_every_api_name_resolves_and_nothing_else_is_offered():
    import ega.api as api

    for name in api.__all__:
        assert getattr(api, name) is not None, name
    assert dir(api) == api.__all__
    with pytest.raises(AttributeError, match="no attribute 'get_plugin_manager'; it offers"):
        api.get_plugin_manager  # noqa: B018 (the core's, not a plugin's)


def test_importing_the_api_loads_neither_mujoco_nor_pinocchio():
    """Names load on first use: a vision backend that takes only the data types does not pay
    for the simulator or the kinematics."""
    code = ("import sys; from ega.api import Capture, PrimitiveSet, hookimpl; "
            "print(sorted(m for m in ('mujoco', 'pinocchio', 'coal', 'ompl') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_type_checkers_see_the_api_names_from_where_they_load():
    """``ega.api`` loads names lazily; its ``if TYPE_CHECKING:`` imports give type checkers
    and IDEs the same names, from the same modules."""
    import ast

    import ega.api as api

    tree = ast.parse((ROOT / "ega" / "api.py").read_text())
    block = next(n for n in tree.body if isinstance(n, ast.If)
                 and getattr(n.test, "id", "") == "TYPE_CHECKING")
    typed = {a.name: node.module for node in block.body if isinstance(node, ast.ImportFrom)
             for a in node.names}
    assert typed == api._EXPORTS


def test_the_third_party_example_imports_ega_only_through_the_api():
    import ast

    found = []
    for path in sorted((ROOT / "examples" / "ega-panda").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and \
                    (node.module == "ega" or node.module.startswith("ega.")):
                found.append((path.name, node.module))
            elif isinstance(node, ast.Import):
                found += [(path.name, a.name) for a in node.names if a.name.startswith("ega.")]
    assert found and {module for _, module in found} == {"ega.api"}, found
