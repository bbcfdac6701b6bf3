"""``ega.testing``: the embodiment conformance suite as a pytest plugin.

Run it for your embodiment package with::

    pytest -p ega.testing --ega-embodiment mybot

It adds the tests of :mod:`ega.testing.conformance`, parametrised over every registered
embodiment (test id = the embodiment's name; ``--ega-embodiment NAME``, repeatable, restricts
them). The project's own test run loads the plugin through its pytest ``addopts``.

When the suite is added (``--ega-conformance``):

- ``on``: always; ``off``: never;
- ``auto`` (default): when ``--ega-embodiment`` is given, when ``-p ega.testing`` is on the
  command line, or when pytest collects its configured ``testpaths`` (a plain ``pytest``);
  not when you run chosen files or directories.

Importing this module is cheap (no MuJoCo, no Pinocchio).
"""

from __future__ import annotations

import importlib
import os
from typing import Any

import pytest

CONFORMANCE_MODULE = "ega.testing.conformance"


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("ega", "ega embodiment conformance")
    group.addoption("--ega-embodiment", action="append", default=[], metavar="NAME",
                    help="run the conformance suite for this registered embodiment only "
                         "(repeatable)")
    group.addoption("--ega-conformance", choices=("auto", "on", "off"), default="auto",
                    help="add the embodiment conformance suite (default: auto, see "
                         "ega.testing)")


def pytest_configure(config: pytest.Config) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")  # the conformance suite renders headless
    config.addinivalue_line("markers", "ega_conformance: the ega embodiment conformance suite")
    config.addinivalue_line("markers", "slow: long runs (the conformance suite has a few)")


def selected_embodiments(config: pytest.Config) -> list[str]:
    """The embodiment names the suite runs for (registered, restricted by the option)."""
    from ega.errors import UnknownNameError
    from ega.plugins.manager import get_plugin_manager

    names = get_plugin_manager().embodiments.names()
    wanted = config.getoption("--ega-embodiment") or []
    for name in wanted:
        if name not in names:
            raise pytest.UsageError(str(UnknownNameError("embodiment", name, names)))
    return [n for n in names if not wanted or n in wanted]


def _wanted(config: pytest.Config) -> bool:
    mode = config.getoption("--ega-conformance")
    if mode != "auto":
        return mode == "on"
    if config.getoption("--ega-embodiment"):
        return True
    cli = [str(a) for a in config.invocation_params.args]
    explicit = any(a == "ega.testing" or a.endswith("-pega.testing") for a in cli)
    return explicit or config.args_source is not pytest.Config.ArgsSource.ARGS


class _ConformanceModule(pytest.Module):
    """The conformance module, taken from ``sys.modules`` (never imported by file path)."""

    def _getobj(self) -> Any:
        return importlib.import_module(CONFORMANCE_MODULE)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    """Append the conformance tests (before ``-m`` / ``-k`` deselect)."""
    if not _wanted(config):
        return
    selected_embodiments(config)  # a bad --ega-embodiment is a usage error, before collecting
    module = importlib.import_module(CONFORMANCE_MODULE)
    if any(getattr(i, "module", None) is module for i in items):
        return
    from pathlib import Path

    node = _ConformanceModule.from_parent(session, path=Path(module.__file__ or ""),
                                          nodeid=CONFORMANCE_MODULE)
    for item in session.genitems(node):
        item.add_marker(pytest.mark.ega_conformance)
        items.append(item)


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """Parametrise ``ega_embodiment_name`` over the selected embodiments."""
    if "ega_embodiment_name" in metafunc.fixturenames:
        names = selected_embodiments(metafunc.config)
        metafunc.parametrize("ega_embodiment_name", names, ids=names, scope="module")
