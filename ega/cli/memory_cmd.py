"""``ega memory stats FILE``, ``export FILE --csv DIR`` and ``merge OUT IN...``."""

from __future__ import annotations

import click

from ega.cli.base import echo_json


def _open(file: str):  # noqa: ANN202 - EpisodicMemory, imported lazily
    from ega.behaviour.memory import EpisodicMemory

    return EpisodicMemory(file, read_only=True)


@click.group()
def memory() -> None:
    """Inspect, export and merge episodic-memory files."""


@memory.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def stats(file: str, as_json: bool) -> None:
    """Summarise FILE: runs, attempts by sensed label and EGA type, against ground truth."""
    with _open(file) as mem:
        data = mem.stats()
    if as_json:
        echo_json(data)
        return
    if not data["runs"]:
        click.echo(f"{file}: no runs")
    for run in data["runs"]:
        state = "finished" if run["finished"] else "unfinished"
        click.echo(f"run {run['id']}: {run['embodiment']} on {run['scene']} "
                   f"(backend {run['backend']}, ranker {run['ranker']}, seed {run['seed']}), "
                   f"{run['attempts']}/{run['budget']} attempts, {run['captures']} captures, "
                   f"{state}")
        labels = run["labels"]
        click.echo("  sensed: " + ", ".join(f"{k} {v}" for k, v in labels.items() if v))
        for ega, counts in run["by_ega"].items():
            click.echo(f"  EGA {ega}: " + ", ".join(f"{k} {v}" for k, v in counts.items() if v))
        truth = run["truth"]
        click.echo("  truth (lifted / not): " + ", ".join(
            f"{k} {t['lifted']}/{t['not_lifted']}" for k, t in truth.items()
            if t["lifted"] + t["not_lifted"]))


@memory.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--csv", "csv_dir", required=True, type=click.Path(file_okay=False),
              help="Directory for runs.csv, captures.csv, hypotheses.csv, attempts.csv.")
def export(file: str, csv_dir: str) -> None:
    """Write FILE's tables as plain CSV files."""
    with _open(file) as mem:
        for path in mem.export_csv(csv_dir):
            click.echo(str(path))


@memory.command()
@click.argument("out", type=click.Path(dir_okay=False))
@click.argument("inputs", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the ega.memory-merge/1 JSON.")
def merge(out: str, inputs: tuple[str, ...], as_json: bool) -> None:
    """Add the runs of INPUTS to OUT (created when missing): runs keep their ids and
    provenance; a run already in OUT or named twice is refused and nothing is written."""
    from ega.behaviour.merge import merge_memories

    result = merge_memories(out, inputs)
    if as_json:
        echo_json(result.to_json())
        return
    for run in result.runs:
        moved = "" if run.id == run.source_id else f" (was run {run.source_id})"
        click.echo(f"{run.source}: run {run.id}{moved}")
    click.echo(f"merged {len(result.runs)} run(s), {result.captures} capture(s), "
               f"{result.attempts} attempt(s) from {len(inputs)} file(s) into {out} "
               f"({result.total_runs} run(s) now)")
