"""Shared CLI plumbing: lazily loaded subcommands, one-line errors and JSON output."""

from __future__ import annotations

import importlib
import json
import sys
from typing import Any

import click

from ega.errors import EgaError


class EgaGroup(click.Group):
    """A click group whose subcommands are imported on use, and that turns :class:`EgaError`
    into one line on stderr with its exit code (2 for bad input)."""

    def __init__(self, *args: Any, commands_table: dict[str, tuple[str, str]] | None = None,
                 **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.commands_table = commands_table or {}

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*super().list_commands(ctx), *self.commands_table})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        command = super().get_command(ctx, cmd_name)
        if command is not None or cmd_name not in self.commands_table:
            return command
        module = importlib.import_module(self.commands_table[cmd_name][0])
        command = getattr(module, cmd_name.replace("-", "_"))
        self.add_command(command, cmd_name)
        return command

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, self.commands_table[name][1]) if name in self.commands_table
                else (name, (self.commands[name].get_short_help_str()))
                for name in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def invoke(self, ctx: click.Context) -> Any:
        import errno
        import sqlite3

        try:
            return super().invoke(ctx)
        except EgaError as exc:
            click.echo(f"ega: error: {exc}", err=True)
            ctx.exit(exc.exit_code)
        except (sqlite3.DatabaseError, OSError) as exc:  # a full disk, not a bug: one line
            full = (isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT)) or \
                "disk is full" in str(exc) or "disk I/O error" in str(exc)
            if not full:
                if isinstance(exc, sqlite3.DatabaseError):
                    reason = " ".join(str(exc).split())[:160]
                    click.echo(f"ega: error: a memory file is damaged ({reason})", err=True)
                    ctx.exit(2)
                raise
            click.echo(f"ega: error: the disk is full ({exc}); what was already recorded is "
                       "kept (each capture and attempt is one transaction): free space and "
                       "continue with --resume", err=True)
            ctx.exit(1)


DEFAULT_BACKEND = "stereo"
"""The vision backend every command uses unless told otherwise (``--backend``): the method's
own front end on the rendered pair. ``oracle`` reads the true edges from the simulator."""

LOOK_CHOICES = ("textured", "flat")
"""``--look`` values: the keys of :data:`ega.sim.textures.LOOKS` (not imported here, so that
the CLI starts without MuJoCo; a test keeps the two equal)."""


def ctrl_c_interrupts() -> None:
    """Make Ctrl-C (SIGINT) raise KeyboardInterrupt even when ega started with SIGINT ignored:
    a background job of a non-interactive shell inherits SIG_IGN, and Python then installs no
    handler, so a long command (a live viewer, a campaign) would run on through Ctrl-C."""
    import signal

    signal.signal(signal.SIGINT, signal.default_int_handler)


def echo_json(data: Any) -> None:
    """Print ``data`` as JSON on stdout."""
    json.dump(data, sys.stdout, indent=1, allow_nan=False)
    sys.stdout.write("\n")


def warn_broken_plugins() -> None:
    """One stderr line per broken plugin (commands go on without it)."""
    from ega.plugins.manager import get_plugin_manager

    for info in get_plugin_manager().broken():
        click.echo(f"ega: warning: plugin {info.name!r} is broken: {info.error}", err=True)
