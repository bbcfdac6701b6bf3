"""``ega campaign CAMPAIGN.toml``: run a campaign file's grid of benches and learning curves
on one executor, resumable; print one table per protocol (docs/bench.md, Campaigns)."""

from __future__ import annotations

import shlex
import shutil
import sys
import time
from typing import TYPE_CHECKING, Any

import click

from ega.cli.base import ctrl_c_interrupts, echo_json

if TYPE_CHECKING:
    from ega.bench.campaign import Campaign


@click.command()
@click.argument("campaign_file", metavar="CAMPAIGN.toml", type=click.Path(dir_okay=False))
@click.option("--executor", "executor_name", type=click.Choice(["local", "ray"]), default=None,
              help="local: fresh processes here; ray: one Ray task per round (the ray extra). "
                   "Default: the file's [campaign] executor, else local.")
@click.option("--address", default=None,
              help="--executor ray: the Ray cluster's head (HOST:PORT, or auto); default: the "
                   "file's, else a local Ray instance.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Rounds in parallel (local, or the local Ray instance's CPUs). Default: the "
                   "file's, else 1.")
@click.option("--out", "out_dir", default=None, type=click.Path(file_okay=False),
              help="The campaign's directory. Default: the file's [campaign] out, else "
                   "ega-campaign.")
@click.option("--dry-run", is_flag=True,
              help="Print the plan (cells, rounds, how many are already done); run nothing.")
@click.option("--json", "as_json", is_flag=True,
              help="Print the ega.campaign/1 JSON (with --dry-run: the plan's).")
def campaign(campaign_file: str, executor_name: str | None, address: str | None,
             workers: int | None, out_dir: str | None, dry_run: bool, as_json: bool) -> None:
    """Run CAMPAIGN.toml: every cell of its [[bench]] grid (embodiments x variants x protocols x
    seeds x backends) and its learning curves, all rounds through one executor; finished
    rounds are kept, so after a crash or Ctrl-C the same command goes on where it stopped.
    Writes each cell's bench.json and OUT/campaign.json; `ega report OUT` prints the tables
    again."""
    from ega.bench.campaign import check_earlier, load, plan, plan_document, run_campaign
    from ega.bench.executors import make_executor
    from ega.cli.base import warn_broken_plugins

    warn_broken_plugins()
    c = load(campaign_file, out=out_dir).with_options(executor=executor_name, workers=workers,
                                                      address=address)
    p = plan(c)
    check_earlier(p)
    doc = plan_document(p)
    if dry_run:
        if as_json:
            echo_json(doc)
        else:
            click.echo(plan_text(doc, _again(campaign_file, executor_name, address, workers,
                                             out_dir)))
        return
    executor = make_executor(c.executor, c.workers, c.address)
    click.echo(f"campaign {c.source}: {doc['total']} rounds ({doc['done']} done) in "
               f"{len(doc['cells'])} cell(s) and {len(doc['curves'])} learning curve(s), "
               f"{_where(c)}, into {c.out}/", err=True)
    bar = ProgressLine(doc["total"], doc["done"])
    ctrl_c_interrupts()  # also when started as a background job (SIGINT inherited ignored)
    try:
        with executor:
            result = run_campaign(c, executor, bar)
    except KeyboardInterrupt:
        bar.close()
        again = _again(campaign_file, executor_name, address, workers, out_dir)
        click.echo(f"ega: interrupted: {bar.done} of {bar.total} rounds are finished and kept; "
                   f"run the same command again to go on: {again}", err=True)
        sys.exit(130)
    bar.close()
    if as_json:
        echo_json(result)
        return
    click.echo(campaign_tables(result))


def _again(campaign_file: str, executor: str | None, address: str | None,
           workers: int | None, out: str | None) -> str:
    """The command line that runs this campaign again."""
    args = ["ega", "campaign", campaign_file]
    for name, value in (("--executor", executor), ("--address", address),
                        ("--workers", workers), ("--out", out)):
        if value is not None:
            args += [name, str(value)]
    return shlex.join(args)


def _where(c: Campaign) -> str:
    if c.executor == "local":
        return f"{c.workers} worker(s)"
    return f"on the Ray cluster at {c.address}" if c.address else \
        f"{c.workers} worker(s) on a local Ray instance"


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class ProgressLine:
    """The campaign's progress on stderr, over all its rounds, with an ETA (from the rounds run
    so far in this run): on a terminal one line updated in place, else a line per round."""

    def __init__(self, total: int, done: int) -> None:
        self.total, self.done = total, done
        self._first = done
        self._t0 = time.monotonic()
        self._tty = sys.stderr.isatty()
        self._drawn = False

    def eta(self) -> float | None:
        """Seconds left [s] at the pace of this run's rounds so far (None before the first)."""
        ran = self.done - self._first
        if ran <= 0:
            return None
        return (time.monotonic() - self._t0) / ran * max(0, self.total - self.done)

    def __call__(self, summary: dict[str, Any], where: str, done: int, total: int) -> None:
        self.done, self.total = done, total
        eta = self.eta()
        what = summary.get("error") or (f"{summary['attempts']} attempts, "
                                        f"{summary['outcomes'].get('successful', 0)} successful")
        line = (f"[{done:>{len(str(total))}}/{total}] {100 * done / max(total, 1):3.0f}% ETA "
                f"{'-' if eta is None else _duration(eta)}  {where} {summary.get('variant', '')} "
                f"{summary.get('scene', '')}: {what}")
        if self._tty:
            width = shutil.get_terminal_size().columns - 1
            click.echo("\r" + line[:width] + "\x1b[K", nl=False, err=True)
            self._drawn = True
        else:
            click.echo(line, err=True)

    def close(self) -> None:
        """End the updated line (a terminal)."""
        if self._drawn:
            click.echo("", err=True)
            self._drawn = False


def plan_text(doc: dict[str, Any], again: str) -> str:
    """The dry run: each cell and curve with its rounds and how many are done."""
    names = [c["name"] for c in [*doc["cells"], *doc["curves"]]]
    width = max([len(n) for n in names] + [4]) + 2
    lines = [f"campaign {doc['source']}: {len(doc['cells'])} cell(s), {len(doc['curves'])} "
             f"learning curve(s), {doc['total']} rounds ({doc['done']} done), into "
             f"{doc['out']}/",
             f"{'cell':<{width}}{'variants':<36}{'rounds':>7}{'attempts':>9}{'done':>6}"]
    for c in doc["cells"]:
        lines.append(f"{c['name']:<{width}}{', '.join(c['variants']):<36}{c['rounds']:>7}"
                     f"{c['attempts']:>9}{c['done']:>6}")
    for c in doc["curves"]:
        what = (f"sizes {', '.join(map(str, c['sizes']))}: {c['rounds']} training + "
                f"{c['held_out']} held-out x {len(c['sizes']) + 1}")
        lines.append(f"{c['name']:<{width}}{what:<36}{c['planned']:>7}{c['attempts']:>9}"
                     f"{c['done']:>6}")
    workers = f"{doc['workers']} worker(s)"
    lines.append(f"executor {doc['executor']}, {workers}"
                 + (f", cluster {doc['address']}" if doc.get("address") else "")
                 + f"; to run it: {again.replace(' --dry-run', '')}")
    return "\n".join(lines)


def campaign_tables(doc: dict[str, Any]) -> str:
    """One table per protocol (a row per cell and variant: GSR, DR with their 95 % intervals,
    outcomes), then each learning curve's table."""
    from ega.bench.curve import curve_table
    from ega.cli.bench_cmd import FOOTER, metrics_cells, metrics_head, variants_line

    ran = f"{doc['workers']} worker(s)" + ("" if doc["executor"] == "local"
                                           else f" ({doc['executor']})")
    lines = [f"campaign {doc['source']} in {doc['out']}/"
             + (f": wall {doc['wall']:.0f} s with {ran}, {doc['resumed']} round(s) kept from "
                "earlier" if doc.get("finished") else
                ": not finished (run the campaign again to go on)")]
    protocols = list(dict.fromkeys(c["protocol"] for c in doc["cells"]))
    for protocol in protocols:
        cells = [c for c in doc["cells"] if c["protocol"] == protocol]
        labels = [c["name"].removeprefix(f"{protocol}/") for c in cells]
        width = max(len(label) for label in labels) + 2
        head = f"{'cell':<{width}}{'variant':<16}{metrics_head()}"
        lines += ["", f"{protocol}: {len(cells)} cell(s)", head, "-" * len(head)]
        for label, c in zip(labels, cells, strict=True):
            if "metrics" not in c:
                lines.append(f"{label:<{width}}not finished ({c['done']} of {c['rounds']} "
                             "rounds done when the campaign started)")
                continue
            for k, (variant, m) in enumerate(c["metrics"].items()):
                lines.append(f"{label if k == 0 else '':<{width}}{variant:<16}{metrics_cells(m)}")
                if m["errors"]:
                    lines.append(f"  {m['errors']} more round(s) failed, not counted above: "
                                 f"see {c['bench']}")
        lines.append(FOOTER)
        lines.append(variants_line({v for c in cells for v in c["variants"]}))
    if doc["cells"]:
        lines.append(f"each cell's memories and bench.json: {doc['out']}/PROTOCOL/CELL/")
    for c in doc["curves"]:
        lines.append("")
        if "result" not in c:
            lines.append(f"{c['name']}: not finished ({c['done']} of {c['planned']} rounds done "
                         "when the campaign started)")
            continue
        lines.append(curve_table({**c["result"], "file": c["curve"]}))
        if "plot" in c:
            lines.append(f"plot: {c['plot']}")
    return "\n".join(lines)
