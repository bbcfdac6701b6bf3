"""Every command that perceives uses the same vision backend unless told otherwise, and says
which one in its help."""

from __future__ import annotations

import click
from click.testing import CliRunner

from ega.cli import COMMANDS, cli
from ega.cli.base import DEFAULT_BACKEND


def _backend_options() -> dict[str, click.Option]:
    ctx = click.Context(cli)
    out = {}
    for name in COMMANDS:
        command = cli.get_command(ctx, name)
        assert command is not None
        for param in command.params:
            if isinstance(param, click.Option) and "--backend" in param.opts:
                out[name] = param
    return out


def test_one_default_backend_across_commands():
    options = _backend_options()
    assert {"run", "bench", "view", "perceive"} <= set(options)
    assert {name: o.default for name, o in options.items()} == \
        {name: DEFAULT_BACKEND for name in options}
    assert DEFAULT_BACKEND == "stereo"


def test_each_help_shows_the_default():
    for name in _backend_options():
        res = CliRunner().invoke(cli, [name, "--help"])
        assert res.exit_code == 0
        assert f"[default: {DEFAULT_BACKEND}]" in " ".join(res.output.split()), name
