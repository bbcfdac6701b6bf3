"""The tables of an ``ega.report/1`` document as :class:`Table` values (title, header, rows),
and their plain-text rendering, columns side by side. :mod:`ega.report.html` renders the
same tables as HTML."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ega.outcome import LABELS
from ega.report.tables import FUNNEL, FUNNEL_LABELS


@dataclass(frozen=True)
class Table:
    """One titled table: a header row and rows of cells (first column: the row's name)."""

    title: str
    header: list[str]
    rows: list[list[Any]]
    note: str = ""

    def cells(self) -> list[list[str]]:
        """The header and the rows as the strings shown."""
        return [[str(h) for h in self.header]] + [[cell(v) for v in r] for r in self.rows]


def cell(v: Any) -> str:
    """A value as shown in a table: floats with one decimal."""
    if isinstance(v, float):
        return f"{v:.1f}"
    return str(v)


def table(title: str, header: Sequence[str], rows: Sequence[Sequence[Any]],
          note: str = "") -> str:
    """A titled, right-aligned text table (first column left-aligned)."""
    return table_text(Table(title, list(header), [list(r) for r in rows], note))


def table_text(t: Table) -> str:
    """``t`` as text: right-aligned columns (the first left-aligned), its note below."""
    cells = t.cells()
    widths = [max(len(r[i]) for r in cells) for i in range(len(t.header))]
    lines = [t.title, "-" * len(t.title)]
    for k, r in enumerate(cells):
        line = "  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i])
                         for i, c in enumerate(r))
        lines.append(line.rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    if t.note:
        lines.append(t.note)
    return "\n".join(lines)


def interval(ci: Sequence[float]) -> str:
    """A 95 % interval of a share as ``lo-hi%`` (whole percent)."""
    return f"{100 * ci[0]:.0f}-{100 * ci[1]:.0f}%"


def column_tags(columns: Sequence[str]) -> list[str]:
    """``[A]``, ``[B]`` … for tables with several columns' cells side by side; none for one."""
    return [""] if len(columns) == 1 else [f"[{chr(65 + i)}]" for i in range(len(columns))]


def _outcome_table(title: str, data: dict[str, dict[str, dict[str, Any]]], columns: list[str],
                   percent: bool, note: str = "", extra: Sequence[str] = (),
                   ci: bool = True) -> Table:
    keys = list(dict.fromkeys(k for c in columns for k in data.get(c, {})))
    tags = column_tags(columns)
    names = ["n", *extra, LABELS[0], *(["95% CI"] if ci else []), *LABELS[1:]]
    header = ["", *(f"{tag} {h}".lstrip() if i == 0 else h for tag in tags
                    for i, h in enumerate(names))]
    rows = []
    for k in keys:
        row: list[Any] = [k]
        for c in columns:
            t = data.get(c, {}).get(k)
            if t is None:
                row += ["-"] * len(names)
                continue
            n = t["attempts"]
            shown = [f"{100.0 * t[o] / n:.0f}%" if percent and n else t[o] for o in LABELS]
            row += [n, *(t.get(e, 0) for e in extra), shown[0],
                    *([interval(t["successful_ci"])] if ci else []), *shown[1:]]
        rows.append(row)
    legend = "" if len(columns) == 1 else "\n".join(
        f"{t} = {c}" for t, c in zip(tags, columns, strict=True))
    ci_note = "95% CI: Wilson interval of the successful share" if ci else ""
    return Table(title, header, rows, "\n".join(x for x in (legend, ci_note, note) if x))


def tables(report: dict[str, Any]) -> list[Table]:
    """Every table of ``report``, in the order :func:`render` prints them."""
    cols: list[str] = report["columns"]
    out = []
    totals = report["totals"]
    out.append(Table("Outcomes", ["", "attempts", LABELS[0], "95% CI", *LABELS[1:]],
                     [[c, totals[c]["attempts"], totals[c][LABELS[0]],
                       interval(totals[c]["successful_ci"]),
                       *(totals[c][k] for k in LABELS[1:])] for c in cols]))

    f = report["funnel"]
    out.append(Table("Table 1 - filter funnel, summed over captures", ["", *cols],
                     [[FUNNEL_LABELS[n], *(f[c][n] for c in cols)] for n in FUNNEL]
                     + [["captures", *(f[c]["captures"] for c in cols)]],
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
    out.append(Table("Table 2 - per capture: mean [min-max]", ["", *cols], rows))

    out.append(_outcome_table("Table 3 - outcomes per object (%)", report["outcomes_by_object"],
                              cols, True, report["object_rule"]))
    out.append(_outcome_table("Table 4 - outcomes per scene (counts)",
                              report["outcomes_by_scene"], cols, False,
                              "runs: runs of that scene; removed: objects removed to the drop zone "
                              "(ground truth)", extra=("runs", "removed"), ci=False))
    out.append(_outcome_table("Outcomes per grasp type (counts)", report["outcomes_by_ega"],
                              cols, False))

    t5 = report["successful_ega_types"]
    types = sorted({k for c in cols for k in t5[c]})
    out.append(Table("Table 5 - types of the successful grasps", ["", *cols],
                     [[t, *(f"{t5[c][t]['percent']:.0f}% ({t5[c][t]['count']})" if t in t5[c]
                            else "-" for c in cols)] for t in types]))

    for c in cols:
        m = report["confusion"][c]
        truths = list(next(iter(m.values())))
        out.append(Table(f"Sensed label (rows) vs ground truth (columns) - {c}",
                         ["sensed \\ truth", *truths],
                         [[lab, *(m[lab][t] for t in truths)] for lab in m]))
    return out


def render(report: dict[str, Any]) -> str:
    """All tables of ``report`` as text."""
    head = (f"ega report: {len(report['runs'])} runs from {len(report['files'])} file(s); "
            f"columns: {', '.join(report['columns'])}")
    return "\n\n".join([head, *(table_text(t) for t in tables(report))]) + "\n"
