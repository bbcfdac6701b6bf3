"""``ega bench PROTOCOL --embodiment NAME``: run a benchmark protocol, print GSR/DR/outcomes."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import click

from ega.bench.protocols import VARIANTS as VARIANT_NAMES
from ega.cli.base import DEFAULT_BACKEND, LOOK_CHOICES, echo_json
from ega.cli.config import config_option, write_options
from ega.outcome import LABELS

if TYPE_CHECKING:
    from ega.bench.executors import LocalExecutor, RayExecutor


def _progress(summary: dict[str, Any], done: int, total: int) -> None:
    o = summary["outcomes"]
    what = summary.get("error") or (f"{summary['attempts']} attempts, {o['successful']} "
                                    f"successful, removed {summary['removed']}/"
                                    f"{summary['objects']}")
    click.echo(f"round {done:>3}/{total} {summary['variant']:<16} {summary['scene']:<22} "
               f"{what}", err=True)


@click.command()
@config_option()
@click.argument("protocol",
                type=click.Choice(["single", "complex", "pile", "packed", "learning"]))
@click.option("--embodiment", required=True, help="Registered embodiment (ega embodiments).")
@click.option("--rounds", type=click.IntRange(min=1), default=None,
              help="Rounds (single: poses per object; complex: repetitions of the five "
                   "scenes; learning: training rounds, held-out rounds = rounds // 2 per "
                   "ranker). Default: single 2, complex 1, pile/packed 5, learning 12.")
@click.option("--attempts", type=click.IntRange(min=1), default=None,
              help="Attempt budget per round. Default: single 3, complex 30, pile/packed 15, "
                   "learning 6.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Bench seed; round r runs with seed 1000*seed + r.")
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True,
              help="Rounds in parallel (each round always runs in a fresh process).")
@click.option("--backend", default=DEFAULT_BACKEND, show_default=True, help="Vision backend.")
@click.option("--variant", default="ega+verticality", show_default=True,
              help="ega+verticality, ega+random, antipodal or paper (edges-only planning "
                   "world); comma-separated for several.")
@click.option("--compare", is_flag=True,
              help="Run every variant (ega+verticality, ega+random, antipodal, paper) on the "
                   "same rounds.")
@click.option("--objects", default=None, help="single: comma-separated library objects.")
@click.option("--out", "out_dir", default="ega-bench", show_default=True,
              type=click.Path(file_okay=False), help="Bench directory (one memory per round).")
@click.option("--free-gripper", is_flag=True,
              help="Float the embodiment's hand without its arm, as VGN does, so figures "
                   "compare with theirs.")
@click.option("--look", type=click.Choice(LOOK_CHOICES), default="textured", show_default=True,
              help="Simulated surfaces: textured (grain on objects, table, floor) or flat "
                   "(colours only).")
@click.option("--ucb", type=click.FloatRange(min=0.0), default=None,
              help="learning: also run learned:MODEL,ucb=B on the held-out scenes.")
@click.option("--curve", "curve_sizes", default=None, metavar="N1,N2,...",
              help="learning: the learning curve instead: one model per training size (about "
                   "N training attempts each), each and verticality on the same held-out "
                   "rounds; resumable (a rerun keeps the finished rounds). --rounds: training "
                   "rounds (default: 1.2 x the largest size / --attempts).")
@click.option("--held-out", "held_out", type=click.IntRange(min=1), default=None,
              help="--curve: held-out rounds per ranker (default 20).")
@click.option("--executor", "executor_name", type=click.Choice(["local", "ray"]),
              default="local", show_default=True,
              help="local: fresh processes here; ray: one Ray task per round (the ray extra: "
                   "pip install -e \".[ray]\"), on a local Ray instance of --workers CPUs or "
                   "the cluster at --address.")
@click.option("--address", default=None,
              help="--executor ray: the Ray cluster's head (HOST:PORT, or auto); default: "
                   "start a local instance.")
@click.option("--resume", is_flag=True,
              help="Into a directory that holds an earlier bench: keep its finished rounds "
                   "of the same plan, run the rest.")
@click.option("--force", is_flag=True,
              help="Into a directory that holds an earlier bench: delete it first.")
@click.option("--json", "as_json", is_flag=True, help="Print the ega.bench/1 JSON.")
def bench(protocol: str, embodiment: str, rounds: int | None, attempts: int | None, seed: int,
          workers: int, backend: str, variant: str, compare: bool, objects: str | None,
          out_dir: str, free_gripper: bool, look: str, ucb: float | None,
          curve_sizes: str | None, held_out: int | None, executor_name: str,
          address: str | None, resume: bool, force: bool, as_json: bool) -> None:
    """Run PROTOCOL (single, complex, pile, packed): every round in a fresh process into its
    own memory under --out; print grasp success rate (GSR), declutter rate (DR) and outcomes
    per variant. `ega report OUT/PROTOCOL` gives the paper's tables of the same rounds.

    `learning` (paper §7): gather a memory on training scenes, learn the RBF ranker, compare
    verticality and learned on held-out scenes (docs/bench.md)."""
    from ega.bench import VARIANTS, plan_rounds, run_bench
    from ega.bench.executors import make_executor
    from ega.cli.base import warn_broken_plugins
    from ega.plugins.manager import get_plugin_manager

    if resume and force:
        raise click.UsageError("--resume and --force exclude each other")
    on_existing = "resume" if resume else "force" if force else "refuse"
    if address and executor_name != "ray":
        raise click.UsageError("--address applies to --executor ray only")
    executor = make_executor(executor_name, workers, address)  # no ray: one line, naming the extra
    warn_broken_plugins()
    get_plugin_manager().embodiments.get(embodiment)  # an unknown name fails before spawning
    get_plugin_manager().vision_backends.get(backend)
    if held_out is not None and curve_sizes is None:
        raise click.UsageError("--held-out applies to --curve only")
    if curve_sizes is not None:
        if protocol != "learning":
            raise click.UsageError("--curve applies to the learning protocol only")
        if resume or force or ucb is not None:
            raise click.UsageError("--curve resumes by itself (a rerun keeps the finished "
                                   "rounds); --resume, --force and --ucb do not apply")
        with executor:
            _curve(embodiment, _sizes(curve_sizes), rounds, held_out, attempts, seed,
                   executor, backend, out_dir, as_json,
                   bool(compare or objects or free_gripper or variant != "ega+verticality"))
        return
    if protocol == "learning":
        if resume:
            raise click.UsageError("--resume applies to single, complex, pile and packed; the "
                                   "learning bench trains on all its rounds at once")
        from pathlib import Path

        from ega.bench.runner import claim_directory

        claim_directory(Path(out_dir) / "learning", on_existing)
        with executor:
            _learning(embodiment, rounds, attempts, seed, executor, backend, out_dir, ucb,
                      as_json, bool(compare or objects or free_gripper
                                    or variant != "ega+verticality"))
        _write_back(out_dir, protocol)
        return
    if ucb is not None:
        raise click.UsageError("--ucb applies to the learning protocol only")
    variants = list(VARIANTS) if compare else [v.strip() for v in variant.split(",")]
    names = [o.strip() for o in objects.split(",") if o.strip()] if objects else None
    jobs = plan_rounds(protocol, embodiment=embodiment, rounds=rounds, seed=seed,
                       attempts=attempts, variants=variants, backend=backend, out=out_dir,
                       objects=names, free_gripper=free_gripper, look=look)
    click.echo(f"bench {protocol}: {len(jobs)} rounds, {_where(executor)}, into "
               f"{out_dir}/{protocol}/", err=True)
    with executor:
        doc = run_bench(jobs, out=out_dir, progress=_progress, on_existing=on_existing,
                        executor=executor)
    _write_back(out_dir, protocol)
    if doc["resumed"]:
        click.echo(f"resumed: {doc['resumed']} of {len(jobs)} rounds kept from the earlier "
                   "bench", err=True)
    if as_json:
        echo_json(doc)
        return
    click.echo(table(doc))


def _write_back(out_dir: str, protocol: str) -> None:
    """The bench's options as ``OUT/PROTOCOL/bench.toml``: ``ega bench PROTOCOL --config`` on
    it (with another --out) runs the same bench again."""
    path = write_options(f"{out_dir}/{protocol}/bench.toml",
                         f"ega bench {protocol} --config {out_dir}/{protocol}/bench.toml "
                         "--out OTHER_DIR")
    click.echo(f"options: {path}", err=True)


def _where(executor: LocalExecutor | RayExecutor) -> str:
    """How the rounds run, for the first line."""
    from ega.bench.executors import RayExecutor

    if not isinstance(executor, RayExecutor):
        return f"{executor.workers} worker(s)"
    if executor.address:
        return f"on the Ray cluster at {executor.address}"
    return f"{executor.workers} worker(s) on a local Ray instance"


def _ran_with(doc: dict[str, Any]) -> str:
    executor = doc.get("executor", "local")
    return f"{doc['workers']} worker(s)" + ("" if executor == "local" else f" ({executor})")


def _pct_ci(value: float, ci: tuple[float, float]) -> str:
    return f"{100 * value:.0f}% [{100 * ci[0]:.0f}-{100 * ci[1]:.0f}]"


def metrics_head() -> str:
    """The headers of a bench table's numbers (rounds … att/min), after its name column."""
    return (f"{'rounds':>7}{'attempts':>9}{'GSR [95% CI]':>16}{'GSR(s)':>8}{'DR [95% CI]':>16}"
            + "".join(f"{o:>13}" for o in LABELS) + f"{'att/min':>9}")


def metrics_cells(m: dict[str, Any]) -> str:
    """A bench table's numbers of one variant's metrics (:func:`ega.bench.metrics`), under
    :func:`metrics_head`."""
    return (f"{m['rounds']:>7}{m['attempts']:>9}{_pct_ci(m['gsr'], m['gsr_ci']):>16}"
            f"{100 * m['gsr_sensed']:>7.0f}%{_pct_ci(m['dr'], m['dr_ci']):>16}"
            + "".join(f"{m['outcomes'][o]:>13}" for o in LABELS)
            + f"{m['attempts_per_min']:>9.1f}")


FOOTER = ("GSR: object held after the lift (ground truth) / attempts; GSR(s): sensed "
          "successful / attempts; DR: removed / placed (pooled over rounds); 95 % Wilson "
          "intervals")
"""What a bench table's columns mean (its last lines but two)."""


def variants_line(names: Any) -> str:
    """The bench table's line that spells out the variants among ``names``."""
    return "variants: " + "; ".join(f"{k} = {' + '.join(v)}" for k, v in VARIANT_NAMES.items()
                                    if k in names)


def table(doc: dict[str, Any]) -> str:
    """The bench's one table: a row per variant, GSR and DR with their 95 % intervals, and
    the objects each variant left behind."""
    from ega.behaviour.coverage import coverage_lines

    head = f"{'variant':<16}{metrics_head()}"
    robot = doc["embodiment"] + (" (free gripper)" if doc.get("free_gripper") else "")
    lines = [f"{doc['protocol']} on {robot} (backend {doc['backend']}); wall "
             f"{doc['wall']:.0f} s with {_ran_with(doc)}", head, "-" * len(head)]
    for name, m in doc["variants"].items():
        lines.append(f"{name:<16}{metrics_cells(m)}")
        if m["errors"]:
            lines.append(f"  {m['errors']} more round(s) failed, not counted above: see "
                         f"{doc['file']}")
        left = coverage_lines(m.get("coverage", {}))
        if left and doc["protocol"] in ("pile", "packed", "complex"):
            lines.append("  left in the scene (ground truth), and how far their hypotheses got:")
            lines.extend(f"  {line}" for line in left)
    lines.append(FOOTER)
    lines.append(variants_line(doc["variants"]))
    lines.append(f"memories and bench.json: {doc['file'].rsplit('/', 1)[0]}/")
    return "\n".join(lines)


def _learning(embodiment: str, rounds: int | None, attempts: int | None, seed: int,
              executor: LocalExecutor | RayExecutor, backend: str, out_dir: str,
              ucb: float | None, as_json: bool,
              variant_options: bool) -> None:
    """``ega bench learning``: run :func:`ega.bench.learning.run_learning`, print its table."""
    from ega.bench.learning import run_learning

    if variant_options:
        raise click.UsageError("--variant, --compare, --objects and --free-gripper do not "
                               "apply to the learning protocol (it compares verticality and "
                               "learned with the arm)")
    click.echo(f"bench learning: training, then held-out rounds, {_where(executor)}, into "
               f"{out_dir}/learning/", err=True)
    doc = run_learning(embodiment=embodiment, rounds=rounds, attempts=attempts, seed=seed,
                       backend=backend, out=out_dir, ucb=ucb, progress=_progress,
                       executor=executor)
    if as_json:
        echo_json(doc)
        return
    click.echo(learning_table(doc))


def _sizes(text: str) -> list[int]:
    """``--curve 100,300,1000`` as training sizes."""
    try:
        sizes = [int(n) for n in text.split(",") if n.strip()]
    except ValueError:
        sizes = []
    if not sizes or min(sizes) < 1:
        raise click.BadParameter(f"expected training attempts like 100,300,1000, got {text!r}",
                                 param_hint="--curve")
    return sizes


DEFAULT_HELD_OUT = 20
"""``--curve``: held-out rounds per ranker unless ``--held-out``."""


def _curve(embodiment: str, sizes: list[int], rounds: int | None, held_out: int | None,
           attempts: int | None, seed: int, executor: LocalExecutor | RayExecutor,
           backend: str, out_dir: str, as_json: bool, variant_options: bool) -> None:
    """``ega bench learning --curve``: :func:`ega.bench.curve.run_curve`, its table and
    ``curve.png``."""
    import math

    from ega.bench.curve import CURVE, curve_table, run_curve, write_plot
    from ega.bench.learning import DEFAULT_ATTEMPTS

    if variant_options:
        raise click.UsageError("--variant, --compare, --objects and --free-gripper do not "
                               "apply to the learning curve")
    attempts = attempts or DEFAULT_ATTEMPTS
    rounds = rounds or math.ceil(1.2 * max(sizes) / attempts)
    held_out = held_out or DEFAULT_HELD_OUT
    click.echo(f"bench learning --curve {','.join(map(str, sizes))}: {rounds} training rounds, "
               f"{held_out} held-out rounds per ranker, {_where(executor)}, into "
               f"{out_dir}/{CURVE}/", err=True)
    doc = run_curve(embodiment=embodiment, sizes=sizes, rounds=rounds, held_out=held_out,
                    attempts=attempts, seed=seed, backend=backend, out=out_dir,
                    executor=executor, progress=_progress)
    if doc["resumed"]:
        click.echo(f"resumed: {doc['resumed']} rounds kept from an earlier run", err=True)
    plot = write_plot(doc, f"{out_dir}/{CURVE}/curve.png")
    if as_json:
        echo_json(doc)
        return
    click.echo(curve_table(doc))
    click.echo(f"plot: {plot}")


def _mean_sd(result: dict[str, Any], key: str) -> str:
    return f"{result[key]['mean']:.2f} ± {result[key]['sd']:.2f}"


def learning_table(doc: dict[str, Any]) -> str:
    """The learning bench: training data, the paper's evaluation, one row per held-out ranker."""
    sec = doc["learning"]
    t = sec["training"]
    seeds = [s for _, s in t["scenes"]]
    held_seeds = [s for _, s in sec["held_out"]["scenes"]]
    lines = [f"learning on {doc['embodiment']} (backend {doc['backend']}); wall "
             f"{doc['wall']:.0f} s with {_ran_with(doc)}",
             f"training: {t['rounds']} rounds (verticality {t['rankers']['verticality']}, "
             f"random {t['rankers']['random']}), seeds {seeds[0]}..{seeds[-1]}: {t['attempts']} "
             f"attempts, {t['evaluated']} evaluated, {t['trainable']} trainable "
             f"({t['successful']} successful, {t['unstable']} unstable left out)"]
    ev = sec["evaluation"]
    if "skipped" in ev:
        lines.append(f"evaluation (paper §7) skipped: {ev['skipped']}")
    else:
        lines.append(f"evaluation (paper §7, {ev['repeats']} splits {ev['train_size']}/"
                     f"{ev['test_size']}, top {ev['top']}): random "
                     f"{_mean_sd(ev, 'random_success')}, learned "
                     f"{_mean_sd(ev, 'learned_success')}")
    if sec["skipped"]:
        lines.append(f"learned ranker skipped: {sec['skipped']}")
    else:
        lines.append(f"model: {sec['model']} ({t['trainable']} attempts, {sec['units']} units)")
    head = (f"{'held-out ranker':<16}{'rounds':>7}{'attempts':>9}{'succ(s)':>8}{'GSR(s)':>8}"
            f"{'lifted':>7}{'GSR':>7}{'DR':>7}" + "".join(f"{o:>{len(o) + 2}}" for o in LABELS))
    lines += [f"held-out: seeds {held_seeds[0]}..{held_seeds[-1]}, the same scenes per ranker",
              head, "-" * len(head)]
    for name, m in doc["variants"].items():
        lines.append(f"{name:<16}{m['rounds']:>7}{m['attempts']:>9}"
                     f"{m['outcomes']['successful']:>8}{100 * m['gsr_sensed']:>7.0f}%"
                     f"{m['lifted']:>7}{100 * m['gsr']:>6.0f}%{100 * m['dr']:>6.0f}%"
                     + "".join(f"{m['outcomes'][o]:>{len(o) + 2}}" for o in LABELS))
        if m["errors"]:
            lines.append(f"  {m['errors']} more round(s) failed, not counted above: see "
                         f"{doc['file']}")
    for name, r in sec["held_out"]["rankers"].items():
        if "skipped" in r:
            lines.append(f"{name:<16}not run: no model (see above)")
    lines.append("GSR(s): sensed successful / attempts; GSR: object held after the lift "
                 "(ground truth) / attempts; DR: removed / placed (pooled over rounds)")
    lines.append(f"memories, model and bench.json: {doc['file'].rsplit('/', 1)[0]}/")
    return "\n".join(lines)
