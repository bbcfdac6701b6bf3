"""``ega hypotheses FILE``: grasp hypotheses of a primitives file, best first."""

from __future__ import annotations

import click

from ega.cli.base import echo_json


@click.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--embodiment", help="Realise the oppositions on this embodiment.")
@click.option("--max-aperture", type=float, help="d_max of an ideal parallel gripper [m] "
              "(default 0.068; not with --embodiment).")
@click.option("--pinch-aperture", type=float, help="Opening for EGA 3 and 4 [m] (default 0.03).")
@click.option("--ranker", default="verticality", show_default=True, help="NAME or NAME:ARG.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of random rankers.")
@click.option("--limit", type=int, default=20, show_default=True,
              help="Rows to print (text output only; 0 = all).")
@click.option("--json", "as_json", is_flag=True, help="Print ega.hypotheses/1 JSON.")
def hypotheses(
    file: str,
    embodiment: str | None,
    max_aperture: float | None,
    pinch_aperture: float | None,
    ranker: str,
    seed: int,
    limit: int,
    as_json: bool,
) -> None:
    """Print the grasp hypotheses of primitives FILE (ega.primitives/1), best first."""
    from dataclasses import replace

    import numpy as np

    from ega.geometry.hypotheses import generate
    from ega.geometry.params import EgaParams
    from ega.grasping.rankers import checked_scores, rank
    from ega.io.hypotheses_file import hypotheses_to_dict
    from ega.io.primitives_file import read_primitives
    from ega.plugins.manager import get_plugin_manager, make_ranker
    from ega.specs import RankingContext
    from ega.timing import StageTimer

    if embodiment is not None and max_aperture is not None:
        raise click.UsageError("--embodiment and --max-aperture exclude each other")
    for name, value in (("--max-aperture", max_aperture), ("--pinch-aperture", pinch_aperture)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise click.BadParameter(f"expected a positive length in metres, got {value}",
                                     param_hint=name)
    timer = StageTimer()
    with timer.stage("read"):
        prims = read_primitives(file)
    params = EgaParams()
    hand = None
    if embodiment is not None:
        hand = get_plugin_manager().embodiments.get(embodiment).factory()
        params = EgaParams.for_hand(hand.capabilities)
    if max_aperture is not None:
        params = replace(params, max_aperture=max_aperture)
    if pinch_aperture is not None:
        params = replace(params, pinch_aperture=pinch_aperture)
    ranker_impl = make_ranker(ranker)
    result = generate(prims, ega_params=params, timer=timer)
    grasps = result.oppositions
    if hand is not None:
        with timer.stage("realise"):
            grasps = hand.realise(grasps)
    with timer.stage("rank"):
        scores = checked_scores(ranker, ranker_impl.score(grasps, RankingContext(
            prims.camera_position, rng=np.random.default_rng(seed))), len(grasps))
        order = rank(scores)
    grasps, scores = grasps.take(order), scores[order]
    counts = {**result.counts, "hypotheses": len(grasps)}
    if as_json:
        echo_json(hypotheses_to_dict(counts, grasps, scores))
        return
    click.echo("  ".join(f"{k}: {v}" for k, v in counts.items()))
    shown = len(grasps) if limit <= 0 else min(limit, len(grasps))
    click.echo(f"{'#':>4} {'ega':>3} {'score':>7} {'aperture':>8}  {'position [m]':<26}"
               f"{'approach Z_TCP':<24} parents")
    for k in range(shown):
        p, z = grasps.position[k] + 0.0, np.round(grasps.approach[k], 3) + 0.0  # no -0.000
        click.echo(
            f"{k + 1:>4} {grasps.ega[k]:>3} {scores[k]:>7.3f} {grasps.aperture[k]:>8.4f}  "
            f"{p[0]:>8.4f}{p[1]:>8.4f}{p[2]:>8.4f}  {z[0]:>7.3f}{z[1]:>7.3f}{z[2]:>7.3f}  "
            f"  {grasps.parents[k, 0]}, {grasps.parents[k, 1]}"
        )
    if shown < len(grasps):
        click.echo(f"... {len(grasps) - shown} more (--limit 0 shows all)")
    click.echo("time: " + "  ".join(f"{k} {v * 1e3:.1f} ms" for k, v in timer.seconds.items()))
