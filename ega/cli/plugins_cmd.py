"""``ega plugins``, ``ega embodiments``, ``ega backends``, ``ega rankers``."""

from __future__ import annotations

from typing import Any

import click

from ega.cli.base import echo_json, warn_broken_plugins


def _registered_by(name: str) -> dict[str, list[str]]:
    from ega.plugins.manager import get_plugin_manager

    return {
        kind: [e.spec.name for e in registry.entries() if e.provider == name]
        for kind, registry in get_plugin_manager().registries().items()
    }


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def plugins(as_json: bool) -> None:
    """List the loaded plugins, what each registered, and the broken ones with the reason."""
    from ega.plugins.manager import get_plugin_manager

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
    from ega.plugins.manager import get_plugin_manager

    registry = get_plugin_manager().registries()[kind]
    warn_broken_plugins()
    rows = [{"name": e.spec.name, "summary": e.spec.summary, "plugin": e.provider,
             **({"metadata": e.spec.metadata} if e.spec.metadata else {}),
             **({"capabilities": _capabilities(e.spec)} if kind == "embodiments" else {})}
            for e in registry.entries()]
    if as_json:
        echo_json({"format": f"ega.{kind}/1", kind: rows})
        return
    if not rows:
        click.echo(f"no {registry.kind}s registered")
    for row in rows:
        click.echo(f"{row['name']:<16} {row['summary']}  [{row['plugin']}]")
        if kind == "embodiments":
            click.echo(" " * 17 + _capability_line(row["capabilities"]))


CAPABILITY_KEYS = ("ega_types", "max_aperture", "pinch_aperture", "grasp_depth",
                   "approach_distance", "symmetric")


def _capabilities(spec: Any) -> dict[str, Any]:
    """The embodiment's grasp capabilities: from its registration metadata, else built."""
    meta = spec.metadata or {}
    if all(k in meta for k in CAPABILITY_KEYS):
        return {k: meta[k] for k in CAPABILITY_KEYS}
    try:
        c = spec.factory().capabilities
    except Exception as exc:  # a broken factory must not break the listing
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"ega_types": sorted(c.ega_types), "max_aperture": c.max_aperture,
            "pinch_aperture": c.pinch_aperture, "grasp_depth": c.grasp_depth,
            "approach_distance": c.approach_distance, "symmetric": c.symmetric}


def _capability_line(caps: dict[str, Any]) -> str:
    if "error" in caps:
        return f"capabilities unavailable: {caps['error']}"
    mm = lambda v: f"{float(v) * 1e3:.0f} mm"  # noqa: E731
    return (f"EGA {','.join(str(t) for t in caps['ega_types'])}  aperture 0–"
            f"{mm(caps['max_aperture'])}  pinch {mm(caps['pinch_aperture'])}  grasp depth "
            f"{mm(caps['grasp_depth'])}  approach {mm(caps['approach_distance'])}")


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
