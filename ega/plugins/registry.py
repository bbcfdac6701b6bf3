"""Typed registries that plugins add to from their ``ega_register_*`` hooks.

A registry validates on :meth:`Registry.add` (type, name, duplicates) and remembers which plugin
provided each entry, so that a clash names both providers and ``ega plugins`` can show who
registered what.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

from ega.errors import DuplicateNameError, RegistrationError, UnknownNameError

NAME_PATTERN = re.compile(r"^[a-z][a-z0-9_\-]*$")
"""Registered names are CLI values: lower case, digits, ``_`` and ``-``."""


class Named(Protocol):
    """What every registered spec has: a CLI name and a one-line summary."""

    @property
    def name(self) -> str: ...

    @property
    def summary(self) -> str: ...


S = TypeVar("S", bound=Named)


@dataclass(frozen=True)
class Entry(Generic[S]):
    """One registered spec and the plugin that provided it."""

    spec: S
    provider: str


class Registry(Generic[S]):
    """Name -> spec, filled by plugins, validated on :meth:`add`.

    Args:
        kind: what is registered, for messages (``"embodiment"``).
        spec_type: the spec class every added object must be an instance of.
    """

    def __init__(self, kind: str, spec_type: type[S]) -> None:
        self.kind = kind
        self.spec_type = spec_type
        self._entries: dict[str, Entry[S]] = {}
        self.provider = "<direct>"
        """The plugin currently registering; set by the plugin manager around each hook call."""

    def add(self, spec: S) -> S:
        """Register ``spec`` under ``spec.name``; returns it (usable as a decorator on specs)."""
        if not isinstance(spec, self.spec_type):
            raise RegistrationError(
                f"{self.provider}: a {self.kind} must be registered as a "
                f"{self.spec_type.__name__}, got {type(spec).__name__}"
            )
        name = spec.name
        if not isinstance(name, str) or not NAME_PATTERN.match(name):
            raise RegistrationError(
                f"{self.provider}: {self.kind} name {name!r} is not valid; expected lower case "
                f"letters, digits, '_' or '-', starting with a letter"
            )
        if not isinstance(spec.summary, str) or not spec.summary.strip():
            raise RegistrationError(f"{self.provider}: {self.kind} {name!r} needs a summary")
        if name in self._entries:
            raise DuplicateNameError(self.kind, name, self._entries[name].provider, self.provider)
        self._entries[name] = Entry(spec, self.provider)
        return spec

    def remove_provider(self, provider: str) -> None:
        """Drop everything ``provider`` registered (a plugin that failed half-way)."""
        self._entries = {n: e for n, e in self._entries.items() if e.provider != provider}

    def get(self, name: str) -> S:
        """The spec registered as ``name``; an unknown name lists the valid ones."""
        try:
            return self._entries[name].spec
        except KeyError:
            raise UnknownNameError(self.kind, name, self._entries) from None

    def provider_of(self, name: str) -> str:
        """The plugin that registered ``name``."""
        self.get(name)
        return self._entries[name].provider

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._entries)

    def entries(self) -> list[Entry[S]]:
        """Registered entries, sorted by name."""
        return [self._entries[n] for n in self.names()]

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[S]:
        return (e.spec for e in self.entries())

    def __len__(self) -> int:
        return len(self._entries)
