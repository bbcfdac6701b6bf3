"""``ega learn FILE``: train the ranker on the episodic memory, with the paper's evaluation."""

from __future__ import annotations

from pathlib import Path

import click

from ega.cli.base import echo_json


@click.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--repeats", type=click.IntRange(min=1), default=20, show_default=True)
@click.option("--top", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--test-fraction", type=click.FloatRange(0.01, 0.9), default=0.15,
              show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--out", type=click.Path(dir_okay=False), default="ega-model.npz",
              show_default=True, help="Where to write the model trained on all data.")
@click.option("--json", "as_json", is_flag=True, help="Print ega.learn/1 JSON.")
def learn(file: str, repeats: int, top: int, test_fraction: float, seed: int, out: str,
          as_json: bool) -> None:
    """Learn to rank grasps from memory FILE; print top-N learned vs random success."""
    from ega.behaviour.memory import EpisodicMemory
    from ega.errors import InputError
    from ega.learning.evaluation import Dataset, evaluate, train_on_all

    if not Path(file).is_file():
        raise InputError(file, "file", "does not exist")
    with EpisodicMemory(file, read_only=True) as memory:
        data = Dataset.from_attempts(memory.attempts())
    result = evaluate(data, repeats=repeats, top=top, test_fraction=test_fraction, seed=seed)
    model = train_on_all(data, seed=seed, metadata={"memory": str(file), "seed": seed})
    model.save(out)
    report = {"format": "ega.learn/1", **result, "model": str(out)}
    if as_json:
        echo_json(report)
        return
    r, lrn = result["random_success"], result["learned_success"]
    click.echo(f"{result['attempts']} evaluated attempts: train {result['train_size']}, "
               f"test {result['test_size']}, {result['repeats']} repeats, top {top}")
    click.echo(f"random  top-{top} success: {r['mean']:.2f} ± {r['sd']:.2f}")
    click.echo(f"learned top-{top} success: {lrn['mean']:.2f} ± {lrn['sd']:.2f}")
    click.echo(f"model (all {model.metadata['training_size']} trainable attempts) -> {out}")
