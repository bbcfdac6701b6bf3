"""``ega run``: the grasping behaviour on a simulated scene, every attempt into the memory."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from ega.cli.base import DEFAULT_BACKEND, LOOK_CHOICES, echo_json
from ega.cli.config import config_option, file_values
from ega.outcome import LABELS

if TYPE_CHECKING:
    from ega.behaviour.exploration import RunConfig, RunSummary


def _progress(done: int, budget: int, label: str) -> None:
    width = 30
    bar = "#" * (width * done // max(budget, 1))
    line = f"attempt {done:>3}/{budget} [{bar:<{width}}] last: {label}"
    if sys.stderr.isatty():
        click.echo("\r" + line, err=True, nl=done >= budget)
    else:
        click.echo(line, err=True)


def _run_config_fields() -> list[str]:
    """Keys a config file may give ``ega run`` beyond its options: every run setting."""
    from dataclasses import fields

    from ega.behaviour.exploration import RunConfig

    return [f.name for f in fields(RunConfig)]


@click.command()
@config_option(extra=_run_config_fields)
@click.option("--embodiment", required=True, help="Registered embodiment (ega embodiments).")
@click.option("--scene", default="default", show_default=True, help="Preset or TOML file.")
@click.option("--attempts", type=click.IntRange(min=1), default=30, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--backend", default=DEFAULT_BACKEND, show_default=True, help="Vision backend.")
@click.option("--ranker", default="verticality", show_default=True, help="NAME or NAME:ARG.")
@click.option("--memory", default="ega-memory.db", show_default=True,
              type=click.Path(dir_okay=False), help="Episodic-memory file (SQLite).")
@click.option("--resume", is_flag=True, help="Continue the last unfinished run in --memory.")
@click.option("--max-accepted", type=click.IntRange(min=1), default=1, show_default=True,
              help="Hypotheses accepted per capture, tried in order until the scene changes "
                   "(the paper: 5).")
@click.option("--planning-world", type=click.Choice(["surfaces", "edges"]), default="surfaces",
              show_default=True,
              help="surfaces: occupancy map of what the backend sees, with the finger-room "
                   "check (docs/planning-world.md); edges: the paper's, edge primitives only.")
@click.option("--look", type=click.Choice(LOOK_CHOICES), default="textured", show_default=True,
              help="Simulated surfaces: textured (grain on objects, table, floor) or flat "
                   "(colours only).")
@click.option("--json", "as_json", is_flag=True, help="Print ega.run/1 JSON.")
@click.option("--viz", is_flag=True, help="Show the run in meshcat (127.0.0.1).")
@click.option("--viz-wait", is_flag=True,
              help="With --viz (implied): keep the page after the run until Ctrl-C.")
def run(embodiment: str, scene: str, attempts: int, seed: int, backend: str, ranker: str,
        memory: str, resume: bool, max_accepted: int, planning_world: str, look: str,
        as_json: bool, viz: bool, viz_wait: bool) -> None:
    """Look, hypothesise, rank, filter, grasp, sense, remember — until the budget is spent.

    Every setting of the run is stored with it in the memory: `ega rerun MEMORY` runs it
    again, `ega rerun MEMORY --write-config FILE.toml` writes it as a --config file."""
    from ega.behaviour.exploration import RunConfig
    from ega.cli.base import warn_broken_plugins
    from ega.cli.config import check_fields

    warn_broken_plugins()
    more = file_values()
    check_fields(more, RunConfig(embodiment=embodiment))
    config = RunConfig(embodiment=embodiment, scene=scene, attempts=attempts, seed=seed,
                       backend=backend, ranker=ranker, memory=memory,
                       max_accepted=max_accepted, planning_world=planning_world, look=look,
                       **more)
    if not resume:
        say_if_appending(memory)
    execute(config, resume=resume, as_json=as_json, viz=viz or viz_wait, viz_wait=viz_wait)


def say_if_appending(memory: str) -> None:
    """One stderr line when a new run goes into a memory file that already holds runs."""
    if not Path(memory).is_file():
        return
    from ega.behaviour.memory import EpisodicMemory

    with EpisodicMemory(memory, read_only=True) as earlier:
        runs = len(earlier.runs())
    click.echo(f"appending a new run to {memory}, which holds {runs} run"
               f"{'' if runs == 1 else 's'} (--memory FILE for a file of its own)", err=True)


def execute(config: RunConfig, *, resume: bool = False, as_json: bool = False,
            viz: bool = False, viz_wait: bool = False) -> RunSummary:
    """Run ``config`` with the progress bar (and the live viewer), print its summary (or the
    ``ega.run/1`` JSON); the summary is returned. ``viz_wait``: then serve the viewer's page
    until Ctrl-C."""
    from ega.behaviour.exploration import Exploration

    embodiment, scene, seed = config.embodiment, config.scene, config.seed
    backend, ranker, memory_path = config.backend, config.ranker, config.memory
    viewer = None
    if viz:
        from ega.viz import RunViewer  # type: ignore[attr-defined]

        viewer = RunViewer.live(embodiment=embodiment)
        click.echo(f"meshcat: {viewer.url}", err=True)
    summary = Exploration(config, resume=resume, progress=_progress, viewer=viewer).run()
    data = summary.to_json()
    if as_json:
        echo_json(data)
        _keep_viewer(viewer, viz_wait)
        return summary
    click.echo(f"\nrun {summary.run_id}: {embodiment} on {scene} (seed {seed}, backend "
               f"{backend}, ranker {ranker}) — {summary.stop_reason}")
    header = f"{'EGA':<6}{'attempts':>9}" + "".join(f"{k:>14}" for k in LABELS)
    click.echo(header)
    rows = [(str(e), c) for e, c in sorted(summary.by_ega.items())]
    rows.append(("all", summary.outcomes))
    for name, counts in rows:
        n = sum(counts.values())
        cells = "".join(f"{counts.get(k, 0):>7} ({100 * counts.get(k, 0) / max(n, 1):>3.0f}%)"
                        for k in LABELS)
        click.echo(f"{name:<6}{n:>9}{cells}")
    click.echo(f"objects {summary.objects}, removed {summary.removed}, lifted (ground truth) "
               f"{summary.lifted}; {summary.captures} captures, {summary.hypotheses} hypotheses")
    sec = data["seconds"]
    rate = 60.0 * summary.attempts / max(sec["total"], 1e-9)
    stages = {k: v for k, v in sec.items() if k != "to_grasp_median"}
    click.echo("time [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in stages.items())
               + f"  ({rate:.0f} attempts/min)")
    if sec["to_grasp_median"] is not None:
        click.echo(f"from the images to the chosen grasp: median {sec['to_grasp_median']:.2f} s "
                   f"(captures that chose one)")
    click.echo(f"memory: {memory_path}")
    _keep_viewer(viewer, viz_wait)
    return summary


def _keep_viewer(viewer: Any, wait: bool) -> None:
    """``--viz-wait``: serve the run's page until Ctrl-C (one line on stderr says so)."""
    if viewer is not None and wait:
        viewer.keep_open(f"meshcat viewer: {viewer.url} stays open after the run "
                         "(Ctrl-C to stop)", lambda line: click.echo(line, err=True))
