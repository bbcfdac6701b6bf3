"""Errors that reach the user as one line: what, where (file and field) and what was expected."""

from __future__ import annotations

from collections.abc import Iterable


class EgaError(Exception):
    """Base class of every error ``ega`` raises on purpose; the CLI prints it as one line."""

    exit_code: int = 2


class InputError(EgaError):
    """Bad input: names the source (a file, usually), the field and what was expected."""

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source, self.field, self.problem = source, field, problem
        super().__init__(f"{source}: {field}: {problem}")


class UnknownNameError(EgaError, KeyError):
    """A name that is not registered; the message lists the valid names."""

    def __init__(self, kind: str, name: str, valid: Iterable[str]) -> None:
        self.kind, self.name, self.valid = kind, name, sorted(valid)
        listed = ", ".join(self.valid) if self.valid else "none registered"
        super().__init__(f"unknown {kind} {name!r}; valid: {listed}")

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return str(self.args[0])


class DuplicateNameError(EgaError, ValueError):
    """Two providers registered the same name; the message names both."""

    def __init__(self, kind: str, name: str, first: str, second: str) -> None:
        self.kind, self.name, self.first, self.second = kind, name, first, second
        super().__init__(
            f"{kind} {name!r} is registered twice: by {first!r} and by {second!r}"
        )


class RegistrationError(EgaError, ValueError):
    """A plugin tried to register something malformed."""
