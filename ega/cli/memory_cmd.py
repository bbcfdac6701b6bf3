"""``ega memory stats FILE`` and ``ega memory export FILE --csv DIR``."""

from __future__ import annotations

import click

from ega.cli.base import echo_json


def _open(file: str):  # noqa: ANN202 - EpisodicMemory, imported lazily
    from ega.behaviour.memory import EpisodicMemory

    return EpisodicMemory(file, read_only=True)


@click.group()
def memory() -> None:
    """Inspect an episodic-memory file."""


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
