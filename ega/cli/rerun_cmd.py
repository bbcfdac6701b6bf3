"""``ega rerun MEMORY``: run a recorded run again from the settings stored with it, and say
whether it did the same; or write those settings as a ``--config`` file."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

import click
import numpy as np

from ega.errors import InputError

NOT_SETTINGS = frozenset({"world_digest"})
"""Keys of a run's stored config that describe its result, not how to run it."""


def stored_run(memory: str, run_id: int | None) -> tuple[Any, dict[str, Any]]:
    """The run ``run_id`` of the memory file (default: its last) and its stored settings,
    restricted to today's :class:`RunConfig` fields."""
    from ega.behaviour.exploration import RunConfig
    from ega.behaviour.memory import EpisodicMemory

    if not Path(memory).is_file():
        raise InputError(memory, "file", "no such memory file")
    with EpisodicMemory(memory, read_only=True) as mem:
        runs = mem.runs()
    if not runs:
        raise InputError(memory, "runs", "the memory holds no run")
    if run_id is None:
        run = runs[-1]
    else:
        found = [r for r in runs if r.id == run_id]
        if not found:
            raise InputError(memory, "run", f"no run {run_id}; runs: "
                                            + ", ".join(str(r.id) for r in runs))
        run = found[0]
    known = {f.name for f in fields(RunConfig)}
    settings = {k: v for k, v in run.config.items() if k in known}
    dropped = sorted(set(run.config) - known - NOT_SETTINGS)
    if dropped:
        click.echo(f"ega: warning: {memory}: run {run.id} has settings this version does not "
                   f"know, left out: {', '.join(dropped)}", err=True)
    return run, settings


def write_config(settings: dict[str, Any], path: str, origin: str) -> None:
    """``settings`` as a TOML file ``ega run --config`` reads (without ``memory``: the file
    says what to run, the command line where to keep it)."""
    import tomli_w

    body = {k.replace("_", "-"): v for k, v in settings.items() if k != "memory"}
    Path(path).write_text(f"# {origin}\n# ega run --config {path} [--memory FILE]\n"
                          + tomli_w.dumps(body), encoding="utf-8")


def attempt_keys(memory: str, run_id: int) -> list[tuple[int, str, tuple[float, ...]]]:
    """Each attempt of a run as (EGA type, label, TCP position rounded to 0.1 mm)."""
    from ega.behaviour.memory import EpisodicMemory

    with EpisodicMemory(memory, read_only=True) as mem:
        return [(int(r["ega"]), str(r["label"]),
                 tuple(round(float(x), 4) for x in np.asarray(r["tcp"])[:3, 3]))
                for r in mem.tried(run_id)]


def compare(before: list[Any], after: list[Any]) -> str:
    """One line: whether two runs' attempts agree, or where they part."""
    if before == after:
        return f"the same {len(after)} attempts (EGA type, label, TCP) as the recorded run"
    for i, (a, b) in enumerate(zip(before, after, strict=False)):
        if a != b:
            return (f"differs from the recorded run at attempt {i + 1}: recorded EGA {a[0]} "
                    f"{a[1]} at {a[2]}, now EGA {b[0]} {b[1]} at {b[2]}")
    return (f"differs from the recorded run: {len(before)} attempts recorded, {len(after)} now "
            "(the first ones agree)")


@click.command()
@click.argument("memory_file", metavar="MEMORY", type=click.Path(dir_okay=False))
@click.option("--run", "run_id", type=int, default=None, help="Run id (default: the last).")
@click.option("--memory", "out", type=click.Path(dir_okay=False), default=None,
              help="Memory for the new run (default: MEMORY's name with -rerun).")
@click.option("--write-config", "config_out", type=click.Path(dir_okay=False), default=None,
              help="Write the run's settings as a TOML file for `ega run --config`, and stop.")
@click.option("--check", is_flag=True,
              help="Exit 1 when the new run's attempts differ from the recorded ones.")
@click.option("--json", "as_json", is_flag=True, help="Print the new run's ega.run/1 JSON.")
def rerun(memory_file: str, run_id: int | None, out: str | None, config_out: str | None,
          check: bool, as_json: bool) -> None:
    """Run a recorded run of MEMORY again with every setting it was run with (scene, seed,
    backend, ranker, budget and the rest, as stored in the memory), into a memory of its own,
    and compare its attempts with the recorded ones."""
    from ega.behaviour.exploration import RunConfig
    from ega.cli.run_cmd import execute, say_if_appending

    run, settings = stored_run(memory_file, run_id)
    origin = f"run {run.id} of {memory_file}"
    if config_out:
        write_config(settings, config_out, origin)
        click.echo(f"wrote {config_out}: the settings of {origin}")
        return
    src = Path(memory_file)
    target = out or str(src.with_name(f"{src.stem}-rerun{src.suffix or '.db'}"))
    if Path(target).resolve() == src.resolve():
        raise click.UsageError("--memory must be another file than MEMORY: the rerun would "
                               "mix with the run it is compared with")
    say_if_appending(target)
    click.echo(f"rerunning {origin} into {target}", err=True)
    summary = execute(RunConfig(**{**settings, "memory": target}), as_json=as_json)
    verdict = compare(attempt_keys(memory_file, run.id), attempt_keys(target, summary.run_id))
    click.echo(verdict, err=as_json)
    recorded = run.config.get("world_digest")
    if recorded is not None:
        from ega.behaviour.memory import EpisodicMemory

        with EpisodicMemory(target, read_only=True) as mem:
            now = [r for r in mem.runs() if r.id == summary.run_id][0].config.get("world_digest")
        if now != recorded:
            click.echo("ega: warning: the scene built today differs from the recorded one "
                       "(world digest)", err=True)
    if check and not verdict.startswith("the same"):
        raise SystemExit(1)
