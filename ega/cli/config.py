"""``--config FILE.toml``: a command's options from a file (an experiment you can keep, diff
and rerun); options given on the command line override the file's.

A config file holds top-level keys named like the command's long options, with ``-`` or
``_`` (``max-accepted = 5`` or ``max_accepted = 5``); a flag is ``true``/``false``. A command
may accept more keys than it has options (``ega run``: every :class:`RunConfig` field), through
``extra``. Every value is checked when the file is read, so a mistake is reported as one line
naming the file and the key, before anything runs.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

import click

from ega.errors import InputError

F = TypeVar("F", bound=Callable[..., Any])

EXTRA = "ega.config.extra"
"""``ctx.meta`` key: the file's values for keys that are not options of the command."""

SOURCE = "ega.config.file"
"""``ctx.meta`` key: the config file's path (absent without ``--config``)."""

NOT_IN_FILE = frozenset({"config", "as_json", "help"})
"""Options a config file may not set: the file itself, and how the result is printed."""


def read_config(path: str | Path) -> dict[str, Any]:
    """The top-level table of a TOML file, keys with ``_`` for ``-``; a missing file or bad
    TOML is an :class:`InputError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(p), "file", "no such file (expected a TOML config)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(p), "file", f"cannot be read ({exc})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(p), "TOML", str(exc)) from None
    return {key.replace("-", "_"): value for key, value in data.items()}


def _shown(key: str) -> str:
    return key.replace("_", "-")


def _key(option: click.Parameter) -> str:
    """An option's key in a config file: its first long name, ``_`` for ``-`` (``--out`` →
    ``out``, ``--max-accepted`` → ``max_accepted``)."""
    long = [o for o in option.opts if o.startswith("--")]
    return long[0][2:].replace("-", "_") if long else str(option.name)


def _apply(ctx: click.Context, path: str, extra: Callable[[], Iterable[str]] | None) -> None:
    values = read_config(path)
    options = {_key(p): p for p in ctx.command.params
               if isinstance(p, click.Option) and p.name and p.name not in NOT_IN_FILE}
    extra_keys = set(extra()) if extra else set()
    defaults: dict[str, Any] = {}
    rest: dict[str, Any] = {}
    for key, value in values.items():
        if key in options:
            param = options[key]
            if isinstance(value, (dict, list)) and not param.multiple:
                raise InputError(path, _shown(key), f"expected one value for --{_shown(key)}, "
                                                    f"got a {type(value).__name__}")
            try:
                param.type_cast_value(ctx, value)
            except click.BadParameter as exc:
                raise InputError(path, _shown(key), exc.format_message()) from None
            defaults[str(param.name)] = value
        elif key in extra_keys:
            rest[key] = value
        else:
            valid = sorted(_shown(k) for k in {*options, *extra_keys})
            raise InputError(path, _shown(key), f"not an option of `{ctx.info_name}`; valid: "
                                                + ", ".join(valid))
    ctx.default_map = {**(ctx.default_map or {}), **defaults}
    ctx.meta[EXTRA] = rest
    ctx.meta[SOURCE] = path


def config_option(extra: Callable[[], Iterable[str]] | None = None) -> Callable[[F], F]:
    """The ``--config FILE.toml`` option: read before the other options (eager), its values
    become their defaults. ``extra``: the further keys the command accepts (read from
    ``ctx.meta[EXTRA]`` by the command)."""

    def callback(ctx: click.Context, _param: click.Parameter, value: str | None) -> None:
        if value is not None and not ctx.resilient_parsing:
            _apply(ctx, value, extra)

    return click.option(
        "--config", type=click.Path(dir_okay=False), is_eager=True, expose_value=False,
        callback=callback,
        help="Options from a TOML file (keys as the long options: max-accepted = 5); the "
             "command line overrides it.")


def file_values() -> dict[str, Any]:
    """The running command's config-file values for keys that are not its options."""
    return dict(click.get_current_context().meta.get(EXTRA, {}))


def check_fields(values: dict[str, Any], defaults: Any) -> None:
    """Check config-file ``values`` meant for the fields of the dataclass instance
    ``defaults``: each must have the type of the field's default (an integer passes for a
    float) and be finite; :class:`InputError` naming the file and the key otherwise."""
    import math

    source = str(click.get_current_context().meta.get(SOURCE, "config"))
    for key, value in values.items():
        default = getattr(defaults, key)
        kind = type(default)
        ok = isinstance(value, kind) and not (kind is int and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            ok = True
        if not ok:
            raise InputError(source, _shown(key), f"expected {kind.__name__} like {default!r}, "
                                                  f"got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(source, _shown(key), f"expected a finite number, got {value!r}")


KEPT_OUT = frozenset({"config", "as_json", "help", "resume", "force"})
"""Options not written back (:func:`write_options`): how to print, and what to do with an
earlier result, are not part of the experiment."""


def write_options(path: str | Path, comment: str) -> Path:
    """The running command's options, as given or defaulted, as a TOML file its ``--config``
    reads (the experiment written beside its results)."""
    import tomli_w

    ctx = click.get_current_context()
    body = {_shown(_key(p)): ctx.params[p.name] for p in ctx.command.params
            if isinstance(p, click.Option) and p.name in ctx.params and p.name not in KEPT_OUT
            and ctx.params[p.name] is not None}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(f"# {comment}\n" + tomli_w.dumps(body), encoding="utf-8")
    return p
