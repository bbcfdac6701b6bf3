"""The learning curve: held-out success of the learned ranker against the number of training
attempts, beside verticality on the same held-out scenes (issue #17; paper §7).

1. **Gather** the training rounds of the ``learning`` protocol (:func:`plan_training`: the
   same scenes, seeds and rankers), and the held-out rounds of ``verticality``.
2. For each size n: train the RBF ranker on the first training rounds that together hold at
   least n attempts (whole rounds, in round order; the model of a larger n sees every attempt
   of a smaller one), with the paper's offline evaluation (top 10 against random).
3. Run ``learned:<model of n>`` on the same held-out rounds.

Every round is resumable (:mod:`ega.bench.ledger`): a rerun after a crash or a Ctrl-C skips
the finished rounds; the models are trained again from the same memories (deterministic).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ega.bench.learning import PROTOCOL, learn, plan_held_out, plan_training
from ega.bench.ledger import Progress, run_resumable
from ega.bench.runner import metrics
from ega.errors import EgaError

if TYPE_CHECKING:
    from ega.bench.executors import Executor

CURVE = "learning-curve"
"""The directory (under ``out``) and the ``protocol`` of the document."""
HELD_OUT_INDEX = 1_000_000
"""Round index of the first held-out round of verticality (of ``learned-n``: × (n + 1)): the
held-out rounds keep their index when the curve grows (more training rounds, more sizes), so a
longer curve reuses the finished rounds of a shorter one."""


def prefix_rounds(summaries: Sequence[dict[str, Any]], target: int) -> int | None:
    """How many of the first rounds hold at least ``target`` attempts (None: all do not)."""
    total = 0
    for k, summary in enumerate(summaries, 1):
        total += int(summary.get("attempts", 0))
        if total >= target:
            return k
    return None


def run_curve(*, embodiment: str, sizes: Sequence[int], rounds: int, held_out: int,
              attempts: int = 6, seed: int = 0, backend: str = "oracle",
              out: str | Path = "ega-bench", executor: Executor,
              progress: Progress | None = None) -> dict[str, Any]:
    """Gather, train one model per size, compare on the held-out rounds; the
    ``ega.curve/1`` document (also ``<out>/learning-curve/curve.json``)."""
    sizes = sorted({int(n) for n in sizes})
    if not sizes or sizes[0] < 1 or rounds < 1 or held_out < 1 or attempts < 1:
        raise EgaError(f"the learning curve needs sizes >= 1 and at least one round, got "
                       f"sizes={sizes}, rounds={rounds}, held_out={held_out}")
    root = Path(out) / CURVE
    common: dict[str, Any] = {"attempts": attempts, "seed": seed, "embodiment": embodiment,
                              "backend": backend, "out": root}
    t0 = time.perf_counter()
    train = plan_training(rounds=rounds, **common)
    base = plan_held_out("verticality", "verticality", first_index=HELD_OUT_INDEX,
                         rounds=held_out, **common)
    first, kept = run_resumable([*train, *base], executor, progress)
    trained_summaries = first[:rounds]
    points: list[dict[str, Any]] = []
    learned_jobs = []
    for n in sizes:
        used = prefix_rounds(trained_summaries, n)
        point: dict[str, Any] = {"target": n}
        if used is None:
            point["skipped"] = (f"the {rounds} training rounds hold "
                                f"{sum(s['attempts'] for s in trained_summaries)} attempts, "
                                f"fewer than {n}")
            points.append(point)
            continue
        model = root / "models" / f"model-{n}.npz"
        trained = learn([j.memory for j in train[:used]], model, seed)
        point.update(rounds=used, attempts=sum(s["attempts"] for s in trained_summaries[:used]),
                     **{key: trained[key] for key in ("evaluated", "trainable", "successful",
                                                       "unstable", "units", "evaluation",
                                                       "skipped")},
                     model=trained["model"])
        if trained["model"] is not None:
            variant = f"learned-{n}"
            point["variant"] = variant
            learned_jobs += plan_held_out(variant, f"learned:{model}",
                                          first_index=HELD_OUT_INDEX * (n + 1),
                                          rounds=held_out, **common)
        points.append(point)
    second, kept2 = run_resumable(learned_jobs, executor, progress)
    by_variant: dict[str, list[dict[str, Any]]] = {}
    for job, summary in zip([*base, *learned_jobs], [*first[rounds:], *second], strict=True):
        by_variant.setdefault(job.variant, []).append(summary)
    for point in points:
        if "variant" in point:
            point["held_out"] = metrics(by_variant[point["variant"]])
    doc = {
        "format": "ega.curve/1", "protocol": CURVE, "embodiment": embodiment,
        "backend": backend, "seed": seed, "attempts_per_round": attempts,
        "training": {"rounds": rounds, **metrics(trained_summaries)},
        "verticality": metrics(by_variant["verticality"]),
        "held_out": {"rounds": held_out,
                     "scenes": [[s["scene"], s["seed"]] for s in by_variant["verticality"]]},
        "points": points, "executor": executor.name, "workers": executor.workers,
        "wall": time.perf_counter() - t0, "resumed": kept + kept2,
        "source_protocol": PROTOCOL,
    }
    path = root / "curve.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    doc["file"] = str(path)
    return doc


def _pct(m: dict[str, Any]) -> str:
    lo, hi = m["gsr_sensed_ci"]
    return f"{100 * m['gsr_sensed']:.0f}% [{100 * lo:.0f}-{100 * hi:.0f}]"


def curve_table(doc: dict[str, Any]) -> str:
    """The curve as text: one row per training size, verticality beside each."""
    v = doc["verticality"]
    t = doc["training"]
    lines = [f"learning curve on {doc['embodiment']} (backend {doc['backend']}, seed "
             f"{doc['seed']}); wall {doc['wall']:.0f} s with {doc['workers']} worker(s) "
             f"({doc['executor']})",
             f"training: {t['rounds']} rounds, {t['attempts']} attempts (GSR(s) "
             f"{_pct(t)}); held-out: {doc['held_out']['rounds']} rounds per ranker, the same "
             "scenes",
             f"{'training attempts':>18}{'rounds':>8}{'trainable':>10}{'offline top/random':>20}"
             f"{'learned GSR(s) [95% CI]':>26}{'attempts':>9}{'verticality':>20}{'diff':>7}"]
    for p in doc["points"]:
        if "held_out" not in p:
            why = p.get("skipped") or "no model"
            lines.append(f"{p['target']:>18}  skipped: {why}")
            continue
        m = p["held_out"]
        ev = p["evaluation"]
        offline = ("-" if "skipped" in ev else
                   f"{ev['learned_success']['mean']:.2f}/{ev['random_success']['mean']:.2f}")
        diff = 100 * (m["gsr_sensed"] - v["gsr_sensed"])
        lines.append(f"{p['attempts']:>18}{p['rounds']:>8}{p['trainable']:>10}{offline:>20}"
                     f"{_pct(m):>26}{m['attempts']:>9}{_pct(v):>20}{diff:>+6.0f}")
    lines.append("GSR(s): sensed successful / held-out attempts, 95 % Wilson intervals; "
                 "offline: the paper's evaluation on the training attempts (success of the "
                 "learned top 10 / of 10 random, mean of 20 splits)")
    lines.append(f"memories, models and curve.json: {doc['file'].rsplit('/', 1)[0]}/")
    return "\n".join(lines)


def write_plot(doc: dict[str, Any], path: str | Path) -> Path:
    """The curve as a PNG: learned GSR(s) with its interval against training attempts (log x),
    verticality's value and interval as a band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [p for p in doc["points"] if "held_out" in p]
    v = doc["verticality"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    if pts:
        xs = [p["attempts"] for p in pts]
        ys = [100 * p["held_out"]["gsr_sensed"] for p in pts]
        lo = [y - 100 * p["held_out"]["gsr_sensed_ci"][0] for y, p in zip(ys, pts, strict=True)]
        hi = [100 * p["held_out"]["gsr_sensed_ci"][1] - y for y, p in zip(ys, pts, strict=True)]
        ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=4,
                    label="learned, 95 % interval")
        ax.set_xscale("log")
        ax.set_xticks(xs, [str(x) for x in xs])
        ax.set_xticks([], minor=True)  # no log-scale minor labels ("3x10^2") over the sizes
    ax.axhline(100 * v["gsr_sensed"], color="tab:orange", label="verticality")
    ax.axhspan(100 * v["gsr_sensed_ci"][0], 100 * v["gsr_sensed_ci"][1], color="tab:orange",
               alpha=0.15, label="verticality, 95 % interval")
    ax.set_xlabel("training attempts")
    ax.set_ylabel("held-out sensed success [%]")
    ax.set_ylim(0, 100)
    ax.set_title(f"{doc['embodiment']} ({doc['backend']}, seed {doc['seed']}), "
                 f"{doc['held_out']['rounds']} held-out rounds per ranker")
    ax.legend(loc="lower right")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


__all__ = ["CURVE", "curve_table", "prefix_rounds", "run_curve", "write_plot"]
