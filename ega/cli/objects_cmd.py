"""``ega objects`` (the built-in library) and ``ega objects import FILE…`` (what the simulator
makes of a user mesh: pieces, volume, mass, bounding box, fragments, repairs, decomposition)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from ega.cli.base import echo_json


@click.group(invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
@click.pass_context
def objects(ctx: click.Context, as_json: bool) -> None:
    """List the built-in object library: name, mass, size, colour, description."""
    if ctx.invoked_subcommand is not None:
        return
    from ega.sim import library

    rows: list[dict[str, Any]] = []
    for name in library.names():
        o = library.get(name)
        rows.append({"name": name, "mass": o.mass, "size": [round(float(s), 4) for s in o.size],
                     "color": list(o.color), "friction": o.friction, "pieces": len(o.pieces),
                     "description": o.description})
    if as_json:
        echo_json({"format": "ega.objects/1", "objects": rows})
        return
    click.echo(f"{'name':<12} {'mass':>7}  {'size x*y*z [mm]':<17} {'colour':<17} description")
    for r in rows:
        size = "x".join(f"{1000 * s:.0f}" for s in r["size"])
        colour = ",".join(f"{c:.2f}" for c in r["color"])
        click.echo(f"{r['name']:<12} {r['mass']:>5.2f}kg  {size:<17} {colour:<17} "
                   f"{r['description']}")


@objects.command("import")
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--scale", type=float, default=1.0, show_default=True,
              help="File units to metres (0.001 for a file in millimetres).")
@click.option("--color", default="0.5,0.5,0.5", show_default=True, help="R,G,B in [0, 1].")
@click.option("--mass", type=float, default=0.1, show_default=True, help="Mass [kg].")
@click.option("--threshold", type=float, default=None,
              help="CoACD concavity threshold, 0.01-1 (default 0.05; larger: fewer pieces).")
@click.option("--max-pieces", type=int, default=None, help="Most pieces per part (default 16).")
@click.option("--no-decompose", is_flag=True,
              help="One convex hull per part (the physics ignores cavities).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def import_(files: tuple[Path, ...], scale: float, color: str, mass: float,
            threshold: float | None, max_pieces: int | None, no_decompose: bool,
            as_json: bool) -> None:
    """Check mesh files (STL, OBJ) and print what the simulator will use for each."""
    from ega.errors import InputError
    from ega.sim.meshes import import_mesh
    from ega.sim.scene_file import MASS, SCALE, decompose_params

    rgb = _color(color)
    table: dict[str, Any] = {k: v for k, v in (("threshold", threshold),
                                               ("max_pieces", max_pieces)) if v is not None}
    params = None if no_decompose else decompose_params("command line", "import",
                                                  {"decompose": table})
    for name, value, (lo, hi, unit) in (("--scale", scale, SCALE), ("--mass", mass, MASS)):
        if not lo <= value <= hi:
            raise InputError("command line", name, f"expected a number in [{lo:g}, {hi:g}] "
                             f"{unit}, got {value:g}".rstrip())
    rows = []
    for path in files:
        result = import_mesh(path, scale=scale, mass=mass, color=rgb, source=str(path),
                             entry="import", decompose=params)
        rows.append(_row(path, result, not no_decompose))
    if as_json:
        echo_json({"format": "ega.objects-import/1", "meshes": rows})
        return
    for r in rows:
        _print(r)


def _color(text: str) -> tuple[float, float, float]:
    from ega.errors import InputError

    try:
        rgb = tuple(float(c) for c in text.split(","))
    except ValueError:
        rgb = ()
    if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
        raise InputError("command line", "--color", f"expected R,G,B in [0, 1], got {text!r}")
    return rgb  # type: ignore[return-value]


def _row(path: Path, result: Any, decompose: bool) -> dict[str, Any]:
    obj = result.obj
    lo, hi = obj.bounds()
    return {
        "file": str(path), "name": obj.name, "parts": result.parts, "pieces": len(obj.pieces),
        "visual_mesh": bool(obj.visual), "decompose": decompose,
        "volume": result.volume, "pieces_volume": float(sum(p.volume() for p in obj.pieces)),
        "mass": obj.mass, "color": list(obj.color),
        "bounds": [[round(float(x), 6) for x in lo], [round(float(x), 6) for x in hi]],
        "fragments_dropped": len(result.dropped),
        "fragments_volume": float(sum(result.dropped)), "repairs": list(result.repairs),
        "decompose_seconds": round(result.decompose_seconds, 3), "cached": result.cached,
    }


def _print(r: dict[str, Any]) -> None:
    lo, hi = r["bounds"]
    size = " x ".join(f"{1000 * (b - a):.1f}" for a, b in zip(lo, hi, strict=True))
    volume = "not watertight" if r["volume"] is None else f"{r['volume'] * 1e6:.2f} cm³"
    if r["cached"] is None:
        how = "not needed (every part convex)" if r["decompose"] else \
            "off (one convex hull per part)"
    else:
        how = "from the cache" if r["cached"] else f"{r['decompose_seconds']:.2f} s (computed)"
    click.echo(f"{r['file']}: {r['pieces']} convex pieces from {r['parts']} part(s)"
               f"{', visual mesh kept whole' if r['visual_mesh'] else ''}")
    click.echo(f"  volume {volume} (pieces {r['pieces_volume'] * 1e6:.2f} cm³), "
               f"mass {r['mass']:.3f} kg")
    click.echo(f"  bounding box {size} mm")
    click.echo(f"  fragments dropped: {r['fragments_dropped']}"
               + (f" ({r['fragments_volume'] * 1e6:.3g} cm³)" if r["fragments_dropped"] else ""))
    click.echo(f"  repairs: {'; '.join(r['repairs']) or 'none'}")
    click.echo(f"  decomposition: {how}")
