"""PNG plots of an ``ega.report/1`` document (matplotlib, Agg backend: no display needed).

- ``funnel.png`` — Table 1 as horizontal bars, one per filter stage and column, on a log scale:
  how many hypotheses each filter removed, how many were accepted and how many were left
  unevaluated (:func:`funnel_rows` is the data drawn);
- ``success_by_ega.png``, ``success_by_object.png`` — the successful share with its 95 %
  Wilson interval per grasp type and per object (:func:`success_rows`);
- ``outcomes_by_ega.png``, ``outcomes_by_object.png``, ``outcomes_by_scene.png`` — every
  sensed outcome's share, stacked.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from ega.outcome import LABELS
from ega.report.tables import FUNNEL, FUNNEL_LABELS

COLOURS = {"successful": "#2ca02c", "unstable": "#ffbf00", "unsuccessful": "#7f7f7f",
           "collision": "#d62728", "aborted": "#9467bd"}
DPI = 110
"""Resolution of the PNGs [dots per inch]."""
MIN_HEIGHT = 2.0
"""Height of a plot with one row [inch]: title, bars, axis label and legend still fit."""
STAGES = FUNNEL[1:]
"""The funnel chart's bars: every verdict a hypothesis can get (the hypotheses are their sum)."""


def funnel_rows(report: dict[str, Any]) -> list[tuple[str, dict[str, int]]]:
    """The funnel chart's data: (stage label, {column: hypotheses with that verdict}), one per
    filter stage in the filters' order, then accepted and not evaluated."""
    f = report["funnel"]
    return [(FUNNEL_LABELS[s], {c: int(f[c][s]) for c in report["columns"]}) for s in STAGES]


def success_rows(report: dict[str, Any], key: str
                 ) -> dict[str, list[tuple[str, float, float, float, int, int]]]:
    """The success chart's data for table ``key`` (``outcomes_by_ega`` …): per column, rows
    (name, successful share, interval low, interval high, successful, attempts); shares
    0..1."""
    out = {}
    for col in report["columns"]:
        out[col] = [(name, t["successful"] / t["attempts"] if t["attempts"] else 0.0,
                     float(t["successful_ci"][0]), float(t["successful_ci"][1]),
                     int(t["successful"]), int(t["attempts"]))
                    for name, t in report[key][col].items()]
    return out


def render_plots(report: dict[str, Any]) -> dict[str, bytes]:
    """Every plot as PNG bytes, keyed by file name (see the module docstring)."""
    import matplotlib

    matplotlib.use("Agg")
    out = {"funnel.png": _funnel(report),
           "success_by_ega.png": _success(report, "outcomes_by_ega", "grasp type"),
           "success_by_object.png": _success(report, "outcomes_by_object", "object")}
    for key, what in (("outcomes_by_ega", "grasp type"), ("outcomes_by_object", "object"),
                      ("outcomes_by_scene", "scene")):
        out[f"{key}.png"] = _stacked(report, key, what)
    return out


def write_plots(report: dict[str, Any], directory: str | Path,
                pngs: dict[str, bytes] | None = None) -> list[Path]:
    """Write :func:`render_plots` (or ``pngs`` it gave already) into ``directory``
    (created); returns the files."""
    out_dir = Path(directory)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, png in (render_plots(report) if pngs is None else pngs).items():
        (out_dir / name).write_bytes(png)
        written.append(out_dir / name)
    return written


def _png(fig: Any) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    plt.close(fig)
    return buf.getvalue()


def _funnel(report: dict[str, Any]) -> bytes:
    import matplotlib.pyplot as plt

    rows = funnel_rows(report)
    cols = report["columns"]
    height = 0.8 / len(cols)
    fig, ax = plt.subplots(figsize=(8.0, 1.2 + 0.3 * len(rows) * len(cols) + 0.3 * len(cols)))
    cmap = plt.get_cmap("tab10")
    top = max([1, *(n for _, counts in rows for n in counts.values())])
    for j, col in enumerate(cols):
        total = max(int(report["funnel"][col]["hypotheses"]), 1)
        ys = [i + (j - (len(cols) - 1) / 2) * height for i in range(len(rows))]
        counts = [counts[col] for _, counts in rows]
        ax.barh(ys, [max(n, 0) for n in counts], height=height * 0.9, color=cmap(j % 10),
                label=f"{col} ({report['funnel'][col]['hypotheses']} hypotheses, "
                      f"{report['funnel'][col]['captures']} captures)")
        for y, n in zip(ys, counts, strict=True):
            ax.text(max(n, 1) * 1.15, y, f"{n} ({_percent(n, total)})", va="center",
                    fontsize=7)
    ax.set_xscale("log")
    ax.set_xlim(0.8, top * 30)
    ax.set_yticks(range(len(rows)), [label for label, _ in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("hypotheses (log scale; the % is of all hypotheses of the column)")
    ax.set_title("Filter funnel (Table 1): hypotheses per verdict, summed over captures",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12 - 0.02 * len(cols)),
              frameon=False)
    fig.tight_layout()
    return _png(fig)


def _percent(n: int, total: int) -> str:
    p = 100 * n / total
    return "<0.1%" if 0 < p < 0.1 else f"{p:.1f}%"


def _success(report: dict[str, Any], key: str, what: str) -> bytes:
    import matplotlib.pyplot as plt

    data = success_rows(report, key)
    cols = report["columns"]
    names = list(dict.fromkeys(r[0] for c in cols for r in data[c]))  # one row per name
    at = {name: i for i, name in enumerate(names)}
    fig, axes = plt.subplots(1, len(cols),
                             figsize=(4.5 * len(cols), max(MIN_HEIGHT, 1.2 + 0.3 * len(names))),
                             squeeze=False, sharex=True, sharey=True)
    for ax, col in zip(axes[0], cols, strict=True):
        rows = data[col]
        ys = [at[r[0]] for r in rows]
        rate = [100 * r[1] for r in rows]
        err = [[100 * (r[1] - r[2]) for r in rows], [100 * (r[3] - r[1]) for r in rows]]
        ax.errorbar(rate, ys, xerr=err, fmt="o", color=COLOURS["successful"], ecolor="black",
                    elinewidth=1, capsize=3, markersize=4)
        for y, r in zip(ys, rows, strict=True):
            ax.text(103, y, f"{r[4]}/{r[5]}", va="center", fontsize=7)
        ax.set_yticks(range(len(names)), names)
        ax.set_ylim(len(names) - 0.5, -0.5)
        ax.set_xlim(0, 118)
        ax.set_xticks([0, 25, 50, 75, 100])
        ax.grid(axis="x", alpha=0.3)
        ax.set_title(col, fontsize=9)
        ax.set_xlabel("successful [%], 95 % Wilson interval")
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel(what)
    fig.tight_layout()
    return _png(fig)


def _stacked(report: dict[str, Any], key: str, what: str) -> bytes:
    import matplotlib.pyplot as plt

    cols = report["columns"]
    rows = max(1, max(len(report[key][c]) for c in cols))
    fig, axes = plt.subplots(1, len(cols),
                             figsize=(4.5 * len(cols), max(MIN_HEIGHT, 1.2 + 0.32 * rows)),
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
    return _png(fig)
