"""``ega new embodiment``: an out-of-tree embodiment package from an arm-only URDF."""

from __future__ import annotations

import click


@click.group("new")
def new() -> None:
    """Write a new plugin package from a template."""


@new.command("embodiment")
@click.argument("name")
@click.option("--urdf", "urdf", required=True, type=click.Path(dir_okay=False),
              help="The arm's URDF (arm only: the gripper is added at --tip-link).")
@click.option("--gripper", type=click.Choice(["parallel"]), default="parallel",
              show_default=True, help="The gripper to put on the flange: a generic parallel "
              "gripper.")
@click.option("--stroke", type=float, default=0.08, show_default=True,
              help="The gripper's widest opening between the pads [m].")
@click.option("--grip-force", type=float, default=40.0, show_default=True,
              help="The gripper's constant force per finger [N].")
@click.option("--tip-link", default=None,
              help="The flange link the gripper goes on, z out of the flange (default: "
                   "tool0, flange or ee_link, else the end of the longest chain).")
@click.option("--base-link", default=None,
              help="The link that stands on the floor (default: the URDF's root, or its "
                   "child under a root 'world' link).")
@click.option("--srdf", type=click.Path(dir_okay=False), default=None,
              help="An SRDF whose disable_collisions pairs to leave out of the self-collision "
                   "checks (default: the pairs that touch in every sampled pose).")
@click.option("--package-dir", "package_dirs", multiple=True, type=click.Path(file_okay=False),
              help="A root of the URDF's package:// mesh URIs (repeatable; the URDF's own "
                   "parent directories are searched too).")
@click.option("--workspace", default=None, metavar="XMIN,YMIN,XMAX,YMAX",
              help="Where objects lie on the floor, in the arm's base frame [m] (default: "
                   "0.30,-0.20,0.55,0.20, that of the built-in embodiments); home is chosen "
                   "above its centre.")
@click.option("--out", "out", default=".", show_default=True, type=click.Path(file_okay=False),
              help="Where to write the package directory ega-NAME.")
def embodiment(name: str, urdf: str, gripper: str, stroke: float, grip_force: float,
               tip_link: str | None, base_link: str | None, srdf: str | None,
               package_dirs: tuple[str, ...], workspace: str | None, out: str) -> None:
    """Write ega-NAME/: a package (pyproject with the ega entry point, the plugin module, its
    tests running the conformance suite, a README) for the arm of the URDF with a generic
    parallel gripper on its flange. pip install -e it to register NAME."""
    from ega.robot.scaffold import WORKSPACE, new_embodiment

    box = WORKSPACE if workspace is None else _workspace(workspace, WORKSPACE)
    made = new_embodiment(name, urdf, out, tip_link=tip_link, base_link=base_link,
                          stroke=stroke, grip_force=grip_force, srdf=srdf,
                          package_dirs=package_dirs, workspace=box)
    c = made.chain
    click.echo(f"wrote {made.path}/: {name} = {c.name} ({len(c.joints)} joints, "
               f"{c.base} … {c.tip}) + parallel gripper ({stroke * 1e3:.0f} mm)")
    click.echo(f"home [rad]: ({', '.join(f'{q:.3f}' for q in made.home)})")
    click.echo(f"self-collision pairs left out: {len(made.disabled)} ({made.disabled_source})")
    for w in made.warnings:
        click.echo(f"warning: {w}")
    click.echo("next:")
    click.echo(f"  pip install -e {made.path}")
    click.echo(f"  ega grasp-test --embodiment {name} --strict")
    click.echo(f"  pytest {made.path}/tests")


def _workspace(text: str, default: tuple[tuple[float, float, float], tuple[float, float, float]]
               ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``XMIN,YMIN,XMAX,YMAX`` [m] as a workspace box with the default's heights."""
    import math

    try:
        x0, y0, x1, y1 = (float(v) for v in text.split(","))
    except ValueError:
        raise click.BadParameter(f"expected XMIN,YMIN,XMAX,YMAX in metres, got {text!r}",
                                 param_hint="--workspace") from None
    if not all(math.isfinite(v) for v in (x0, y0, x1, y1)) or x0 >= x1 or y0 >= y1:
        raise click.BadParameter(f"expected finite XMIN < XMAX and YMIN < YMAX, got {text!r}",
                                 param_hint="--workspace")
    return (x0, y0, default[0][2]), (x1, y1, default[1][2])
