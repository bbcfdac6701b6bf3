"""``ega report FILE... [--plots DIR] [--html OUT.html [--attempt RUN:ATTEMPT]] [--json]``: the
paper's tables from episodic memories, as text, PNG plots, JSON or one HTML page."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import click

from ega.cli.base import echo_json


@click.command()
@click.argument("files", nargs=-1, required=True, type=click.Path())
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False),
              help="Write PNG plots (funnel; success with intervals per grasp type and "
                   "object; outcomes per grasp type, object, scene) here.")
@click.option("--html", "html_out", type=click.Path(dir_okay=False, path_type=Path),
              help="Write one self-contained page (tables, plots, a viewer snapshot of one "
                   "attempt written beside it) here.")
@click.option("--attempt", "attempt_spec", metavar="RUN:ATTEMPT",
              help="--html: the attempt shown in the viewer snapshot (RUN as numbered in the "
                   "page's runs table, ATTEMPT within the run, both from 1; 'none' for no "
                   "snapshot). Default: the first successful attempt.")
@click.option("--json", "as_json", is_flag=True, help="Print the ega.report/1 JSON.")
def report(files: tuple[str, ...], plots_dir: str | None, html_out: Path | None,
           attempt_spec: str | None, as_json: bool) -> None:
    """Tables 1-5 of the paper (filter funnel, hypothesis counts, outcomes per object, per
    scene, types of the successful grasps) and sensed-vs-truth, from memory FILES (or
    directories of them, e.g. a bench directory); one column per embodiment, split further by
    whatever else differs among the runs (backend, grasp source + ranker, arm or free gripper,
    planning world), so runs that differ are never pooled.

    On a campaign directory (one holding campaign.json, from `ega campaign`): one table per
    protocol (a row per cell and variant) and each learning curve's table."""
    from ega.bench.campaign import is_campaign
    from ega.report.tables import build_report
    from ega.report.text import render

    if attempt_spec is not None and html_out is None:
        raise click.UsageError("--attempt needs --html")
    if any(is_campaign(f) for f in files):
        _campaign(files, bool(plots_dir or html_out), as_json)
        return
    data = build_report(files)
    pngs = None
    if plots_dir or html_out is not None:
        from ega.report.plots import render_plots, write_plots

        pngs = render_plots(data)
        if plots_dir:
            data["plots"] = [str(p) for p in write_plots(data, plots_dir, pngs)]
    if html_out is not None and pngs is not None:
        data["html"] = _write_html(data, pngs, html_out, attempt_spec)
    if as_json:
        echo_json(data)
        return
    click.echo(render(data), nl=False)
    for p in data.get("plots", []):
        click.echo(f"plot: {p}")
    if html_out is not None:
        page = data["html"]
        if page["snapshot"] is not None:
            click.echo(f"snapshot: {page['snapshot']} ({page['caption']})")
        click.echo(f"page: {page['page']} ({page['bytes'] / 1e6:.1f} MB)")


def _campaign(files: tuple[str, ...], other_output: bool, as_json: bool) -> None:
    """The tables of one campaign directory (its ``campaign.json``)."""
    from ega.bench.campaign import read_document
    from ega.cli.campaign_cmd import campaign_tables

    if len(files) > 1 or other_output:
        raise click.UsageError(f"{files[0] if len(files) == 1 else 'a campaign directory'} "
                               "holds a campaign: `ega report CAMPAIGN_DIR` prints its tables "
                               "(with --json its document), alone; for the paper's tables of "
                               "its memories name its cells (CAMPAIGN_DIR/PROTOCOL/CELL)")
    doc = read_document(files[0])
    if as_json:
        echo_json(doc)
        return
    click.echo(campaign_tables(doc))


def _write_html(data: dict[str, Any], pngs: dict[str, bytes], out: Path,
                attempt_spec: str | None) -> dict[str, Any]:
    """The page and (unless ``none``) the snapshot beside it; what was written."""
    from ega.errors import EgaError
    from ega.report.html import render_page
    from ega.report.snapshot import check_attempt, default_attempt, parse_attempt

    pick = None if attempt_spec == "none" else (
        default_attempt(data) if attempt_spec is None else parse_attempt(attempt_spec))
    if pick is not None:
        check_attempt(data, *pick)  # a wrong number fails before the slow parts
    snapshot = None
    info: dict[str, Any] = {"page": str(out), "snapshot": None, "caption": None}
    if pick is not None:
        t0 = time.perf_counter()
        path, caption = _snapshot(data, *pick, out)
        snapshot = (path.name, caption)
        info.update(snapshot=str(path), caption=caption,
                    snapshot_seconds=round(time.perf_counter() - t0, 1))
    page = render_page(data, pngs, snapshot)
    try:
        out.write_text(page, encoding="utf-8")
    except OSError as exc:
        raise EgaError(f"{out}: cannot write the page: {exc.strerror}") from None
    info["bytes"] = len(page.encode("utf-8"))
    return info


def _snapshot(data: dict[str, Any], run: int, attempt: int, out: Path) -> tuple[Path, str]:
    """Draw the attempt with the viewer and save its page beside ``out``."""
    from ega.report.snapshot import attempt_scene, snapshot_path
    from ega.viz import RunViewer

    scene = attempt_scene(data, run, attempt)
    viewer = RunViewer(scene.embodiment)
    viewer.capture(scene.world, scene.primitives)
    viewer.hypotheses(scene.grasps, scene.verdicts)
    viewer.attempt(scene.tcp, scene.label)
    return viewer.save_html(snapshot_path(out, run, attempt)), scene.caption
