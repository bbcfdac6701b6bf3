"""The plugin system: discovery through entry points, validation, broken plugins, env vars."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from plugin_fixtures import EMBODIMENT_PLUGIN, forget_modules, make_distribution

from ega import hookimpl
from ega.errors import DuplicateNameError, EgaError, RegistrationError, UnknownNameError
from ega.plugins.manager import PluginManager
from ega.plugins.registry import Registry
from ega.specs import (
    EmbodimentSpec,
    GraspSource,
    GraspSourceSpec,
    RankerSpec,
    VisionBackendSpec,
)

BROKEN_ON_IMPORT = "raise ImportError('missing dependency: libfoo')\n"


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A temporary site directory on sys.path; fake plugin modules are forgotten after."""
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("EGA_DISABLE_PLUGIN_AUTOLOAD", raising=False)
    monkeypatch.delenv("EGA_DISABLED_PLUGINS", raising=False)
    monkeypatch.delenv("EGA_STRICT_PLUGINS", raising=False)
    yield tmp_path
    forget_modules(["fakebot", "otherbot", "broken", "typo", "badargs", "raiser", "dup1", "dup2"])


def loaded(builtin_only: bool = False) -> PluginManager:
    manager = PluginManager()
    manager.load_entry_points(builtin_only=builtin_only)
    return manager


def test_builtins_register_through_the_entry_point_group():
    manager = loaded()
    builtins = [p for p in manager.plugins.values() if p.builtin]
    assert builtins and all(p.distribution == "ega-grasp" for p in builtins)
    assert manager.rankers.provider_of("verticality") == "rankers"
    assert manager.plugins["rankers"].hooks == ("ega_register_rankers",)


def test_third_party_plugin_is_discovered(site):
    make_distribution(site, "ega-fakebot", {"fakebot": EMBODIMENT_PLUGIN.format(name="fakebot")})
    manager = loaded()
    assert "fakebot" in manager.embodiments
    assert manager.embodiments.provider_of("fakebot") == "fakebot"
    info = manager.plugins["fakebot"]
    assert not info.builtin and info.distribution == "ega-fakebot" and info.version == "1.0"
    bot = manager.embodiments.get("fakebot").factory()
    assert bot.capabilities.max_aperture == 0.05


def test_disable_autoload_loads_only_the_builtins(site, monkeypatch):
    make_distribution(site, "ega-fakebot", {"fakebot": EMBODIMENT_PLUGIN.format(name="fakebot")})
    manager = loaded(builtin_only=True)
    assert "fakebot" not in manager.plugins and "verticality" in manager.rankers


def test_disable_autoload_env_var_in_a_fresh_process(site):
    make_distribution(site, "ega-fakebot", {"fakebot": EMBODIMENT_PLUGIN.format(name="fakebot")})
    env = {**os.environ, "PYTHONPATH": str(site), "EGA_DISABLE_PLUGIN_AUTOLOAD": "1"}
    out = subprocess.run([sys.executable, "-m", "ega.cli", "plugins", "--json"], env=env,
                         capture_output=True, text=True, check=True).stdout
    names = [p["name"] for p in json.loads(out)["plugins"]]
    assert "fakebot" not in names and "rankers" in names
    env.pop("EGA_DISABLE_PLUGIN_AUTOLOAD")
    out = subprocess.run([sys.executable, "-m", "ega.cli", "plugins", "--json"], env=env,
                         capture_output=True, text=True, check=True).stdout
    assert "fakebot" in [p["name"] for p in json.loads(out)["plugins"]]


def test_disabled_plugins_are_not_even_imported(site, monkeypatch):
    make_distribution(site, "ega-broken", {"broken": BROKEN_ON_IMPORT})
    monkeypatch.setenv("EGA_DISABLED_PLUGINS", "broken")
    manager = loaded()
    assert "broken" not in manager.plugins and "broken_plugin" not in sys.modules


def test_plugin_that_fails_to_import_is_listed_as_broken(site):
    make_distribution(site, "ega-broken", {"broken": BROKEN_ON_IMPORT})
    make_distribution(site, "ega-fakebot", {"fakebot": EMBODIMENT_PLUGIN.format(name="fakebot")})
    manager = loaded()
    info = manager.plugins["broken"]
    assert info.broken and "\n" not in info.error
    assert "entry point 'broken'" in info.error and "missing dependency: libfoo" in info.error
    assert "fakebot" in manager.embodiments  # the others still load


def test_strict_mode_raises_on_a_broken_plugin(site, monkeypatch):
    from ega.plugins.manager import PluginError

    make_distribution(site, "ega-broken", {"broken": BROKEN_ON_IMPORT})
    monkeypatch.setenv("EGA_STRICT_PLUGINS", "1")
    with pytest.raises(PluginError, match="broken"):
        loaded()


def test_broken_plugin_does_not_break_help_or_listing(site):
    make_distribution(site, "ega-broken", {"broken": BROKEN_ON_IMPORT})
    make_distribution(site, "ega-fakebot", {"fakebot": EMBODIMENT_PLUGIN.format(name="fakebot")})
    env = {**os.environ, "PYTHONPATH": str(site)}
    run = [sys.executable, "-m", "ega.cli"]
    assert subprocess.run([*run, "--help"], env=env, capture_output=True).returncode == 0
    listing = subprocess.run([*run, "plugins"], env=env, capture_output=True, text=True)
    assert listing.returncode == 0
    lines = listing.stdout.splitlines()
    broken_line = [line for line in lines if line.startswith("broken")]
    assert len(broken_line) == 1 and "BROKEN" in broken_line[0] and "ImportError" in broken_line[0]
    assert any(line.startswith("fakebot") and " ok " in line for line in lines)
    data = json.loads(subprocess.run([*run, "plugins", "--json"], env=env, capture_output=True,
                                     text=True, check=True).stdout)
    status = {p["name"]: p["status"] for p in data["plugins"]}
    assert status["broken"] == "broken" and status["fakebot"] == "ok"
    bots = subprocess.run([*run, "embodiments"], env=env, capture_output=True, text=True)
    assert bots.returncode == 0 and "fakebot" in bots.stdout and "broken" in bots.stderr


def test_duplicate_name_names_both_providers(site):
    make_distribution(site, "ega-dup1", {"dup1": EMBODIMENT_PLUGIN.format(name="twin")})
    make_distribution(site, "ega-dup2", {"dup2": EMBODIMENT_PLUGIN.format(name="twin")})
    manager = loaded()
    assert "twin" in manager.embodiments
    first = manager.embodiments.provider_of("twin")
    second = ({"dup1", "dup2"} - {first}).pop()
    error = manager.plugins[second].error
    assert error and f"'{first}'" in error and f"'{second}'" in error and "twin" in error


def test_a_plugin_cannot_take_over_a_builtin_name(site):
    # whatever order the distributions are found in, the built-in keeps its name
    make_distribution(site, "ega-impostor", {"impostor": EMBODIMENT_PLUGIN.format(
        name="rx60_parallel")})
    for manager in (loaded(), _impostor_first(site)):
        assert manager.embodiments.provider_of("rx60_parallel") != "impostor"
        assert not manager.plugins[manager.embodiments.provider_of("rx60_parallel")].broken
        error = manager.plugins["impostor"].error
        assert error and "rx60_parallel" in error and "'impostor'" in error


def _impostor_first(site) -> PluginManager:
    import importlib.metadata as md

    manager = PluginManager()
    ep = md.EntryPoint("impostor", "impostor_plugin", "ega")
    manager._load_one(ep, "ega-impostor", "1.0", builtin=False)  # found before the built-ins
    manager.load_entry_points(builtin_only=True)
    return manager


def test_a_plugin_that_exits_at_import_or_in_a_hook_is_broken_not_fatal(site):
    make_distribution(site, "ega-exiter", {"exiter": "import sys\nsys.exit(3)\n"})
    make_distribution(site, "ega-raiser", {"raiser": """
        import sys
        from ega import hookimpl

        @hookimpl
        def ega_register_rankers(register):
            sys.exit(4)
    """})
    manager = loaded()
    assert "SystemExit: 3" in manager.plugins["exiter"].error
    assert "verticality" in manager.rankers  # and the built-ins still register
    assert "SystemExit: 4" in manager.plugins["raiser"].error
    forget_modules(["exiter"])


def test_an_embodiment_with_odd_capabilities_is_broken_in_one_line(site):
    odd = EMBODIMENT_PLUGIN.format(name="oddbot").replace(
        "frozenset({1, 3}), 0.05, 0.02", "frozenset({1, 7}), 0.05, 0.02")
    assert "{1, 7}" in odd
    make_distribution(site, "ega-oddbot", {"oddbot": odd})
    manager = loaded()
    error = manager.plugins["oddbot"].error
    assert error and "\n" not in error
    assert "GraspCapabilities.ega_types: expected a non-empty set of EGA types 1-4" in error
    assert "oddbot" not in manager.embodiments and "rx60_parallel" in manager.embodiments
    forget_modules(["oddbot"])


def test_capabilities_are_checked_where_they_are_made():
    from ega.errors import RegistrationError
    from ega.specs import GraspCapabilities

    good = dict(ega_types=frozenset({1, 2}), max_aperture=0.07, pinch_aperture=0.03,
                grasp_depth=0.02, approach_distance=0.1)
    GraspCapabilities(**good)
    for key, bad, message in (("max_aperture", float("nan"), "max_aperture: expected a length"),
                              ("grasp_depth", -0.01, "grasp_depth: expected a length"),
                              ("pinch_aperture", 0.09, "at most max_aperture"),
                              ("ega_types", frozenset(), "non-empty set"),
                              ("approach_distance", "10 cm", "approach_distance")):
        with pytest.raises(RegistrationError, match=message):
            GraspCapabilities(**{**good, key: bad})


def test_registry_duplicate_is_an_error_naming_both():
    registry = Registry("embodiment", EmbodimentSpec)
    registry.provider = "plugin-a"
    registry.add(EmbodimentSpec("bot", "first", object))
    registry.provider = "plugin-b"
    with pytest.raises(DuplicateNameError, match="'plugin-a'.*'plugin-b'"):
        registry.add(EmbodimentSpec("bot", "second", object))


def test_unknown_name_lists_the_valid_ones():
    registry = Registry("ranker", RankerSpec)
    registry.add(RankerSpec("verticality", "v", lambda a: None))
    registry.add(RankerSpec("random", "r", lambda a: None))
    with pytest.raises(UnknownNameError) as err:
        registry.get("learnt")
    assert str(err.value) == "unknown ranker 'learnt'; valid: random, verticality"


@pytest.mark.parametrize("bad", [
    VisionBackendSpec("bot", "wrong spec type", object),
    EmbodimentSpec("Bad Name", "spaces and capitals", object),
    EmbodimentSpec("bot", "  ", object),
])
def test_registry_validates_on_add(bad):
    with pytest.raises(RegistrationError):
        Registry("embodiment", EmbodimentSpec).add(bad)


def test_misspelled_hook_marks_the_plugin_broken(site):
    make_distribution(site, "ega-typo", {"typo": """
        from ega import hookimpl
        @hookimpl
        def ega_register_embodiment(register):
            pass
    """})
    manager = loaded()
    assert "unknown hook(s) ega_register_embodiment" in manager.plugins["typo"].error
    manager.pm.check_pending()  # nothing unvalidated is left registered


def test_hookimpl_with_wrong_arguments_is_broken(site):
    make_distribution(site, "ega-badargs", {"badargs": """
        from ega import hookimpl
        @hookimpl
        def ega_register_rankers(registry):
            pass
    """})
    manager = loaded()
    assert manager.plugins["badargs"].broken and "registry" in manager.plugins["badargs"].error


def test_plugin_that_raises_while_registering_contributes_nothing(site):
    make_distribution(site, "ega-raiser", {"raiser": """
        from ega import hookimpl
        from ega.specs import RankerSpec
        @hookimpl
        def ega_register_rankers(register):
            register.add(RankerSpec("half", "registered before the failure", lambda a: None))
            raise RuntimeError("boom")
    """})
    manager = loaded()
    assert "half" not in manager.rankers and "verticality" in manager.rankers
    assert "RuntimeError: boom" in manager.plugins["raiser"].error


# datasette-style: every hook has a test named test_hook_<hook>


class _InProcess:
    def __init__(self):
        self.seen = []

    @hookimpl
    def ega_register_embodiments(self, register):
        self.seen.append(register)
        register.add(EmbodimentSpec("inproc", "in-process embodiment", object))

    @hookimpl
    def ega_register_vision_backends(self, register):
        self.seen.append(register)
        register.add(VisionBackendSpec("inproc", "in-process backend", object))

    @hookimpl
    def ega_register_rankers(self, register):
        self.seen.append(register)
        register.add(RankerSpec("inproc", "in-process ranker", lambda a: None))

    @hookimpl
    def ega_register_grasp_sources(self, register):
        self.seen.append(register)
        register.add(GraspSourceSpec("inproc", "in-process grasp source", _InProcessSource))


@dataclass
class _InProcessSource:
    """A grasp source that proposes nothing, remembering how it was made."""

    argument: str | None
    embodiment: object
    ega_params: object
    seed: int
    name: str = "inproc"

    def propose(self, capture, primitives):
        from ega.api import Oppositions, Proposal

        return Proposal(Oppositions.empty(), {"seen": 1})


@pytest.fixture
def inproc():
    manager = loaded(builtin_only=True)
    plugin = _InProcess()
    manager.add_plugin(plugin, "inproc")
    return manager, plugin


def test_hook_ega_register_embodiments(inproc):
    manager, plugin = inproc
    assert manager.embodiments.provider_of("inproc") == "inproc"
    assert isinstance(plugin.seen[-1], Registry) and plugin.seen[-1].kind == "embodiment"


def test_hook_ega_register_vision_backends(inproc):
    manager, plugin = inproc
    assert manager.vision_backends.provider_of("inproc") == "inproc"
    assert plugin.seen[-1].kind == "vision backend"


def test_hook_ega_register_rankers(inproc):
    manager, plugin = inproc
    assert {"inproc", "verticality", "random"} <= set(manager.rankers.names())
    manager.remove_plugin("inproc")
    assert "inproc" not in manager.rankers


def test_hook_ega_register_grasp_sources(inproc, monkeypatch):
    """A plugin's grasp source is built from a run's config value like the built-ins."""
    from ega.geometry.params import EgaParams
    from ega.grasping import grasp_sources
    from ega.plugins import manager as manager_module

    manager, plugin = inproc
    assert {"ega", "antipodal", "inproc"} <= set(manager.grasp_sources.names())
    assert manager.grasp_sources.provider_of("ega") == "grasp_sources"
    assert manager.grasp_sources.provider_of("inproc") == "inproc"
    monkeypatch.setattr(manager_module, "_manager", manager)
    source = grasp_sources.make_grasp_source("inproc:fast", "bot", EgaParams(), seed=7)
    assert (source.argument, source.embodiment, source.seed) == ("fast", "bot", 7)
    assert isinstance(source, GraspSource) and source.propose(None, None).counts == {"seen": 1}
    with pytest.raises(UnknownNameError, match="unknown grasp source 'nope'; valid: "
                                               "antipodal, ega, inproc"):
        grasp_sources.make_grasp_source("nope", "bot", EgaParams())
    ega = grasp_sources.make_grasp_source("ega:middle,rgb", "bot", EgaParams())
    assert ega.name == "ega:middle,rgb" and ega.ega_params.parents == "middle"
    with pytest.raises(EgaError, match="grasp source 'ega' takes options"):
        grasp_sources.make_grasp_source("ega:sideways", "bot", EgaParams())


def test_register_hooks_are_called_through_pluggy():
    """pluggy's hook-call monitoring (its tracing) sees each plugin's register call."""
    manager = loaded(builtin_only=True)
    calls = []
    undo = manager.pm.add_hookcall_monitoring(
        lambda name, impls, kwargs: calls.append((name, [i.plugin_name for i in impls])),
        lambda outcome, name, impls, kwargs: None)
    try:
        manager.registries()
    finally:
        undo()
    assert ("ega_register_rankers", ["rankers"]) in calls
    assert ("ega_register_grasp_sources", ["grasp_sources"]) in calls
    assert ("ega_register_embodiments", ["rx60_parallel"]) in calls
    assert all(len(plugins) == 1 for _, plugins in calls)  # one plugin at a time


def test_every_hook_has_a_test():
    from ega.plugins import hookspecs

    hooks = [n for n in dir(hookspecs) if n.startswith("ega_")]
    tests = {n for n in globals() if n.startswith("test_hook_")}
    assert hooks and {f"test_hook_{h}" for h in hooks} <= tests


def test_entry_points_in_pyproject_match_the_installed_ones():
    import importlib.metadata
    import tomllib

    root = Path(__file__).resolve().parents[1]
    declared = tomllib.loads((root / "pyproject.toml").read_text())["project"]["entry-points"]
    installed = {ep.name: ep.value for ep in importlib.metadata.distribution("ega-grasp")
                 .entry_points if ep.group == "ega"}
    assert installed == declared["ega"]
