"""``ega plugins``, ``ega embodiments``, ``ega backends``, ``ega rankers``."""

from __future__ import annotations

from typing import Any

import click

from ega.cli.base import echo_json, warn_broken_plugins


def _registered_by(name: str) -> dict[str, list[str]]:
    from ega.plugins import get_plugin_manager

    return {
        kind: [e.spec.name for e in registry.entries() if e.provider == name]
        for kind, registry in get_plugin_manager().registries().items()
    }


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def plugins(as_json: bool) -> None:
    """List the loaded plugins, what each registered, and the broken ones with the reason."""
    from ega.plugins import get_plugin_manager

    manager = get_plugin_manager()
    manager.registries()
    rows: list[dict[str, Any]] = []
    for info in sorted(manager.plugins.values(), key=lambda p: (not p.builtin, p.name)):
        rows.append({
            "name": info.name,
            "entry_point": info.value,
            "distribution": info.distribution,
            "version": info.version,
            "builtin": info.builtin,
            "status": "broken" if info.broken else "ok",
            "error": info.error,
            "hooks": list(info.hooks),
            "registered": {} if info.broken else _registered_by(info.name),
        })
    if as_json:
        echo_json({"format": "ega.plugins/1", "plugins": rows})
        return
    for row in rows:
        origin = "built-in" if row["builtin"] else f"{row['distribution']} {row['version']}"
        if row["status"] == "broken":
            click.echo(f"{row['name']:<20} BROKEN  {row['error']}")
            continue
        what = "; ".join(f"{k}: {', '.join(v)}" for k, v in row["registered"].items() if v)
        click.echo(f"{row['name']:<20} ok      {origin:<24} {what}")


def _list(kind: str, as_json: bool) -> None:
    from ega.plugins import get_plugin_manager

    registry = get_plugin_manager().registries()[kind]
    warn_broken_plugins()
    rows = [{"name": e.spec.name, "summary": e.spec.summary, "plugin": e.provider,
             **({"metadata": e.spec.metadata} if e.spec.metadata else {})}
            for e in registry.entries()]
    if as_json:
        echo_json({"format": f"ega.{kind}/1", kind: rows})
        return
    if not rows:
        click.echo(f"no {registry.kind}s registered")
    for row in rows:
        click.echo(f"{row['name']:<16} {row['summary']}  [{row['plugin']}]")


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def embodiments(as_json: bool) -> None:
    """List the registered embodiments."""
    _list("embodiments", as_json)


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def backends(as_json: bool) -> None:
    """List the registered vision backends."""
    _list("vision_backends", as_json)


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def rankers(as_json: bool) -> None:
    """List the registered grasp rankers."""
    _list("rankers", as_json)
