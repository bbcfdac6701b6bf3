"""Plugin loading and the typed facade over pluggy.

Plugins are found through the ``ega`` entry-point group, one at a time: a plugin that fails to
import, names a hook that does not exist, or raises while registering is recorded as *broken*
(with a one-line reason naming its entry point) and the others go on. Environment:

- ``EGA_DISABLE_PLUGIN_AUTOLOAD=1``: load only the built-in plugins (those of ``ega-grasp``).
- ``EGA_DISABLED_PLUGINS=a,b``: never load these entry points (not even imported).
- ``EGA_STRICT_PLUGINS=1``: a broken plugin is an error instead of a warning.
"""

from __future__ import annotations

import importlib.metadata
import os
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, TypeVar

import pluggy

from ega.errors import EgaError
from ega.plugins import hookspecs
from ega.plugins.registry import Named, Registry
from ega.specs import EmbodimentSpec, GraspSourceSpec, RankerSpec, VisionBackendSpec

ENTRY_POINT_GROUP = "ega"
BUILTIN_DISTRIBUTION = "ega-grasp"
S = TypeVar("S", bound=Named)


@dataclass(frozen=True)
class PluginInfo:
    """One entry point of the ``ega`` group, loaded or not."""

    name: str
    value: str
    distribution: str
    version: str
    builtin: bool
    hooks: tuple[str, ...] = ()
    error: str | None = None

    @property
    def broken(self) -> bool:
        """True when the plugin could not be loaded or failed while registering."""
        return self.error is not None


class PluginError(EgaError):
    """A broken plugin under ``EGA_STRICT_PLUGINS=1``."""


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or "(no message)"
    return f"{type(exc).__name__}: {text}"


def _env_flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


@dataclass
class PluginManager:
    """The loaded plugins and their registries (the only code that touches ``pm.hook``)."""

    pm: pluggy.PluginManager = field(default_factory=lambda: pluggy.PluginManager("ega"))
    plugins: dict[str, PluginInfo] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.pm.add_hookspecs(hookspecs)

    # --- loading ----------------------------------------------------------------------------

    def load_entry_points(self, builtin_only: bool = False) -> None:
        """Load every entry point of the ``ega`` group (or only ``ega-grasp``'s own)."""
        disabled = {
            n.strip() for n in os.environ.get("EGA_DISABLED_PLUGINS", "").split(",") if n.strip()
        }
        for dist in importlib.metadata.distributions():
            dist_name = dist.metadata["Name"] or "?"
            builtin = dist_name.lower().replace("_", "-") == BUILTIN_DISTRIBUTION
            if builtin_only and not builtin:
                continue
            for ep in dist.entry_points:
                if ep.group != ENTRY_POINT_GROUP or ep.name in disabled:
                    continue
                if ep.name in self.plugins:
                    continue  # the same distribution seen twice on sys.path
                self._load_one(ep, dist_name, dist.version, builtin)

    def _load_one(
        self, ep: importlib.metadata.EntryPoint, dist: str, version: str, builtin: bool
    ) -> None:
        info = PluginInfo(ep.name, ep.value, dist, version, builtin)
        where = f"entry point {ep.name!r} ({ep.value}) of {dist}"
        try:
            plugin = ep.load()
        except (Exception, SystemExit) as exc:  # a third party's import error (or its
            # sys.exit at import) must not break ega
            self._broken(info, f"{where} failed to import: {_one_line(exc)}")
            return
        self.add_plugin(plugin, ep.name, info)

    def add_plugin(self, plugin: object, name: str, info: PluginInfo | None = None) -> None:
        """Register a plugin object or module under ``name`` after checking its hooks."""
        info = info or PluginInfo(name, repr(plugin), "<in-process>", "", builtin=False)
        known = {n for n in dir(hookspecs) if n.startswith("ega_")}
        unknown = [n for n in dir(plugin) if n.startswith("ega_") and n not in known
                   and callable(getattr(plugin, n))]
        if unknown:
            self._broken(info, f"{info.value} ({name}) implements unknown hook(s) "
                               f"{', '.join(unknown)}; valid: {', '.join(sorted(known))}")
            return
        try:
            self.pm.register(plugin, name=name)
        except Exception as exc:
            self._broken(info, f"{info.value} ({name}) could not be registered: {_one_line(exc)}")
            return
        hooks = tuple(sorted(h.name for h in (self.pm.get_hookcallers(plugin) or [])))
        self.plugins[name] = PluginInfo(**{**info.__dict__, "hooks": hooks})
        self.pm.check_pending()

    def remove_plugin(self, name: str) -> None:
        """Unregister a plugin (tests use this to undo an in-process plugin)."""
        if self.pm.get_plugin(name) is not None:
            self.pm.unregister(name=name)
        self.plugins.pop(name, None)
        self.__dict__.pop("embodiments", None)
        self.__dict__.pop("vision_backends", None)
        self.__dict__.pop("rankers", None)
        self.__dict__.pop("grasp_sources", None)

    def _broken(self, info: PluginInfo, reason: str) -> None:
        if _env_flag("EGA_STRICT_PLUGINS"):
            raise PluginError(reason)
        self.plugins[info.name] = PluginInfo(**{**info.__dict__, "error": reason})

    # --- the typed facade: one method per hook ----------------------------------------------

    def _collect(self, hook_name: str, registry: Registry[Any]) -> None:
        """Call one register hook plugin by plugin (through pluggy's hook calling, restricted
        to that plugin), so each entry knows its provider and a plugin that raises is marked
        broken without losing the others' entries."""
        caller = getattr(self.pm.hook, hook_name)
        impls = caller.get_hookimpls()  # registration order, the built-in plugins first: a
        # third party that registers a built-in's name is the one refused, not the built-in
        impls = sorted(impls, key=lambda i: not self.plugins.get(
            i.plugin_name, PluginInfo("", "", "", "", builtin=False)).builtin)
        for impl in impls:
            registry.provider = impl.plugin_name
            # through pluggy (its tracing and hook-call monitoring see it), one plugin at a time
            others = [p for p in self.pm.get_plugins() if p is not impl.plugin]
            call = self.pm.subset_hook_caller(hook_name, remove_plugins=others)
            try:
                call(**{a: registry for a in impl.argnames})
            except (Exception, SystemExit) as exc:
                registry.remove_provider(impl.plugin_name)
                info = self.plugins.get(impl.plugin_name) or PluginInfo(
                    impl.plugin_name, impl.plugin_name, "<in-process>", "", builtin=False
                )
                self._broken(info, f"{info.value} ({impl.plugin_name}) failed in "
                                   f"{hook_name}: {_one_line(exc)}")
        registry.provider = "<direct>"

    def _registry(self, hook: str, kind: str, spec_type: type[S]) -> Registry[S]:
        registry: Registry[S] = Registry(kind, spec_type)
        self._collect(hook, registry)
        return registry

    @cached_property
    def embodiments(self) -> Registry[EmbodimentSpec]:
        """Embodiments registered by ``ega_register_embodiments``."""
        return self._registry("ega_register_embodiments", "embodiment", EmbodimentSpec)

    @cached_property
    def vision_backends(self) -> Registry[VisionBackendSpec]:
        """Vision backends registered by ``ega_register_vision_backends``."""
        return self._registry("ega_register_vision_backends", "vision backend", VisionBackendSpec)

    @cached_property
    def rankers(self) -> Registry[RankerSpec]:
        """Rankers registered by ``ega_register_rankers``."""
        return self._registry("ega_register_rankers", "ranker", RankerSpec)

    @cached_property
    def grasp_sources(self) -> Registry[GraspSourceSpec]:
        """Grasp sources registered by ``ega_register_grasp_sources``."""
        return self._registry("ega_register_grasp_sources", "grasp source", GraspSourceSpec)

    def registries(self) -> dict[str, Registry[Any]]:
        """All registries by kind (fills them)."""
        return {
            "embodiments": self.embodiments,
            "vision_backends": self.vision_backends,
            "rankers": self.rankers,
            "grasp_sources": self.grasp_sources,
        }

    def broken(self) -> list[PluginInfo]:
        """Plugins that could not be loaded or failed while registering."""
        self.registries()
        return [p for p in self.plugins.values() if p.broken]


_manager: PluginManager | None = None


def get_plugin_manager() -> PluginManager:
    """The process-wide plugin manager, loaded on first use."""
    global _manager
    if _manager is None:
        manager = PluginManager()
        manager.load_entry_points(builtin_only=_env_flag("EGA_DISABLE_PLUGIN_AUTOLOAD"))
        _manager = manager
    return _manager


def reset_plugin_manager() -> None:
    """Forget the loaded plugins (the next :func:`get_plugin_manager` loads them again)."""
    global _manager
    _manager = None


def make_ranker(value: str) -> Any:
    """Build the ranker a CLI value names: ``NAME`` or ``NAME:ARGUMENT``."""
    name, _, argument = value.partition(":")
    spec = get_plugin_manager().rankers.get(name)
    return spec.factory(argument or None)

