"""Plain-text rendering of an ``ega.report/1`` document: the paper's tables, columns side by
side."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ega.outcome import LABELS
from ega.report.tables import FUNNEL

SHORT = {"successful": "succ", "unstable": "unst", "unsuccessful": "fail", "collision": "coll",
         "aborted": "abrt"}


def table(title: str, header: Sequence[str], rows: Sequence[Sequence[Any]],
          note: str = "") -> str:
    """A titled, right-aligned text table (first column left-aligned)."""
    cells = [[str(h) for h in header]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [title, "-" * len(title)]
    for k, r in enumerate(cells):
        line = "  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i])
                         for i, c in enumerate(r))
        lines.append(line.rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    if note:
        lines.append(note)
    return "\n".join(lines)


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.1f}"
    return str(v)


def _outcome_table(title: str, data: dict[str, dict[str, dict[str, int]]], columns: list[str],
                   percent: bool, note: str = "", extra: Sequence[str] = ()) -> str:
    keys = list(dict.fromkeys(k for c in columns for k in data.get(c, {})))
    tags = [""] if len(columns) == 1 else [f"[{chr(65 + i)}] " for i in range(len(columns))]
    header = ["", *(f"{tag}{h}" if i == 0 else h for tag in tags
                    for i, h in enumerate(["n", *extra, *(SHORT[o] for o in LABELS)]))]
    rows = []
    for k in keys:
        row: list[Any] = [k]
        for c in columns:
            t = data.get(c, {}).get(k)
            if t is None:
                row += ["-"] * (1 + len(extra) + len(LABELS))
                continue
            n = t["attempts"]
            row += [n, *(t.get(e, 0) for e in extra)]
            row += [f"{100.0 * t[o] / n:.0f}%" if percent and n else t[o] for o in LABELS]
        rows.append(row)
    legend = "" if len(columns) == 1 else "\n".join(
        f"{t.strip()} = {c}" for t, c in zip(tags, columns, strict=True)) + "\n"
    return table(title, header, rows, "\n".join(x for x in (legend.rstrip(), note) if x))


def render(report: dict[str, Any]) -> str:
    """All tables of ``report`` as text."""
    cols: list[str] = report["columns"]
    out = [f"ega report: {len(report['runs'])} runs from {len(report['files'])} file(s); "
           f"columns: {', '.join(cols)}"]

    rows = [[c, *(report["totals"][c][k] for k in ("attempts", *LABELS))] for c in cols]
    out.append(table("Outcomes", ["", "attempts", *(SHORT[o] for o in LABELS)], rows))

    f = report["funnel"]
    names = [*FUNNEL, "captures"]
    labels = ["hypotheses (GH)", "outside ROI", "no room for the fingers", "unreachable",
              "tool in collision", "no collision-free path", "accepted", "not evaluated",
              "captures"]
    out.append(table("Table 1 - filter funnel, summed over captures", ["", *cols],
                     [[lab, *(f[c][n] for c in cols)] for lab, n in zip(labels, names,
                                                                        strict=True)],
                     "not evaluated: left once the capture had its accepted hypotheses "
                     "(RunConfig.max_accepted; the room check runs only as far as that)"))

    h = report["hypothesis_counts"]
    keys = list(dict.fromkeys(k for c in cols for k in h[c]))
    rows = []
    for k in keys:
        row: list[Any] = [k]
        for c in cols:
            v = h[c].get(k)
            row.append("-" if v is None else
                       f"{v['mean']:.1f} [{v['min']:.0f}-{v['max']:.0f}]")
        rows.append(row)
    out.append(table("Table 2 - per capture: mean [min-max]", ["", *cols], rows))

    out.append(_outcome_table("Table 3 - outcomes per object (%)", report["outcomes_by_object"],
                              cols, True, report["object_rule"]))
    out.append(_outcome_table("Table 4 - outcomes per scene (counts)",
                              report["outcomes_by_scene"], cols, False,
                              "runs: runs of that scene; removed: objects removed to the drop zone "
                              "(ground truth)", extra=("runs", "removed")))
    out.append(_outcome_table("Outcomes per grasp type (counts)", report["outcomes_by_ega"],
                              cols, False))

    t5 = report["successful_ega_types"]
    types = sorted({k for c in cols for k in t5[c]})
    rows = [[t, *(f"{t5[c][t]['percent']:.0f}% ({t5[c][t]['count']})" if t in t5[c] else "-"
                  for c in cols)] for t in types]
    out.append(table("Table 5 - types of the successful grasps", ["", *cols], rows))

    for c in cols:
        m = report["confusion"][c]
        truths = list(next(iter(m.values())))
        rows = [[lab, *(m[lab][t] for t in truths)] for lab in m]
        out.append(table(f"Sensed label (rows) vs ground truth (columns) - {c}",
                         ["sensed \\ truth", *truths], rows))
    return "\n\n".join(out) + "\n"
