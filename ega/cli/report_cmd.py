"""``ega report FILE... [--plots DIR] [--json]``: the paper's tables from episodic memories."""

from __future__ import annotations

import click

from ega.cli.base import echo_json


@click.command()
@click.argument("files", nargs=-1, required=True, type=click.Path())
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False),
              help="Write PNG plots (outcomes per grasp type, object, scene; funnel) here.")
@click.option("--json", "as_json", is_flag=True, help="Print the ega.report/1 JSON.")
def report(files: tuple[str, ...], plots_dir: str | None, as_json: bool) -> None:
    """Tables 1-5 of the paper (filter funnel, hypothesis counts, outcomes per object, per
    scene, types of the successful grasps) and sensed-vs-truth, from memory FILES (or
    directories of them, e.g. a bench directory); one column per embodiment (or per
    embodiment/grasp source+ranker when the memories hold several)."""
    from ega.report.tables import build_report
    from ega.report.text import render

    data = build_report(files)
    if plots_dir:
        from ega.report.plots import write_plots

        written = write_plots(data, plots_dir)
        data["plots"] = [str(p) for p in written]
    if as_json:
        echo_json(data)
        return
    click.echo(render(data), nl=False)
    for p in data.get("plots", []):
        click.echo(f"plot: {p}")
