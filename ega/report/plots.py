"""PNG plots of an ``ega.report/1`` document (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ega.outcome import LABELS

COLOURS = {"successful": "#2ca02c", "unstable": "#ffbf00", "unsuccessful": "#7f7f7f",
           "collision": "#d62728", "aborted": "#9467bd"}


def write_plots(report: dict[str, Any], directory: str | Path) -> list[Path]:
    """Write ``outcomes_by_ega.png``, ``outcomes_by_object.png``, ``outcomes_by_scene.png`` and
    ``funnel.png`` into ``directory`` (created); returns the files."""
    import matplotlib

    matplotlib.use("Agg")
    out_dir = Path(directory)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for key, name, title in (("outcomes_by_ega", "outcomes_by_ega.png", "grasp type"),
                             ("outcomes_by_object", "outcomes_by_object.png", "object"),
                             ("outcomes_by_scene", "outcomes_by_scene.png", "scene")):
        written.append(_stacked(report, key, out_dir / name, title))
    written.append(_funnel(report, out_dir / "funnel.png"))
    return written


def _stacked(report: dict[str, Any], key: str, path: Path, what: str) -> Path:
    import matplotlib.pyplot as plt

    cols = report["columns"]
    rows = max(1, max(len(report[key][c]) for c in cols))
    fig, axes = plt.subplots(1, len(cols), figsize=(4.5 * len(cols), 0.9 + 0.32 * rows),
                             squeeze=False, sharex=True)
    for ax, col in zip(axes[0], cols, strict=True):
        data = report[key][col]
        names = list(data)
        left = [0.0] * len(names)
        for o in LABELS:
            share = [100.0 * data[n][o] / max(data[n]["attempts"], 1) for n in names]
            ax.barh(names, share, left=left, color=COLOURS[o], label=o)
            left = [a + b for a, b in zip(left, share, strict=True)]
        for y, n in enumerate(names):
            ax.text(101, y, f"n={data[n]['attempts']}", va="center", fontsize=7)
        ax.set_xlim(0, 115)
        ax.invert_yaxis()
        ax.set_title(col, fontsize=9)
        ax.set_xlabel("attempts [%]")
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel(what)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(LABELS), fontsize=7,
               frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _funnel(report: dict[str, Any], path: Path) -> Path:
    import matplotlib.pyplot as plt

    stages = ("outside_roi", "no_room", "unreachable", "tool_collision", "no_path", "accepted",
              "not_evaluated")
    cols = report["columns"]
    fig, ax = plt.subplots(figsize=(1.2 + 1.6 * len(cols), 3.2))
    bottom = [0.0] * len(cols)
    cmap = plt.get_cmap("tab10")
    for k, s in enumerate(stages):
        share = [100.0 * report["funnel"][c][s] / max(report["funnel"][c]["hypotheses"], 1)
                 for c in cols]
        ax.bar(range(len(cols)), share, bottom=bottom, color=cmap(k), label=s)
        bottom = [a + b for a, b in zip(bottom, share, strict=True)]
    ax.set_xticks(range(len(cols)), [c.replace("/", "\n") for c in cols], fontsize=7)
    ax.set_ylabel("hypotheses [%]")
    ax.set_title("filter verdicts (Table 1)", fontsize=9)
    ax.legend(fontsize=7, bbox_to_anchor=(1.02, 1), loc="upper left", frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
