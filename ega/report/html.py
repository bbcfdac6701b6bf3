"""``ega report --html``: one self-contained HTML page of an ``ega.report/1`` document — the
text report's tables as HTML tables, the plots as embedded PNGs (base64 ``data:`` URLs), the
runs (numbered as ``--attempt RUN:ATTEMPT`` takes them) and a link to the viewer snapshot of
one attempt. Nothing on the page is fetched from a network."""

from __future__ import annotations

import base64
from collections.abc import Mapping
from html import escape
from typing import Any

from ega.report.text import Table, tables

CSS = """
body {font-family: sans-serif; margin: 1.5em; color: #222;}
table {border-collapse: collapse; margin: 0.5em 0 0.3em;}
caption {text-align: left; font-weight: bold; padding: 0.3em 0;}
th, td {border: 1px solid #ccc; padding: 2px 6px; font-size: 0.85em;}
td {text-align: right;} td:first-child {text-align: left;}
th {background: #f0f0f0;}
p.note {font-size: 0.8em; color: #555; margin-top: 0; max-width: 60em;}
figure {margin: 1em 0;} figcaption {font-size: 0.85em; color: #555;}
img {max-width: 100%;}
iframe {width: 100%; height: 70vh; border: 1px solid #ccc;}
"""

PLOT_TITLES = {
    "funnel.png": "Filter funnel: hypotheses per verdict (log scale)",
    "success_by_ega.png": "Successful share per grasp type, 95 % Wilson interval",
    "success_by_object.png": "Successful share per object, 95 % Wilson interval",
    "outcomes_by_ega.png": "Outcomes per grasp type",
    "outcomes_by_object.png": "Outcomes per object",
    "outcomes_by_scene.png": "Outcomes per scene",
}


def table_html(t: Table) -> str:
    """``t`` as an HTML ``<table>`` (its note as a paragraph below)."""
    head, *body = t.cells()
    rows = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in r) + "</tr>\n"
                   for r in body)
    note = "" if not t.note else \
        f'<p class="note">{"<br>".join(escape(x) for x in t.note.splitlines())}</p>\n'
    return (f"<table>\n<caption>{escape(t.title)}</caption>\n<thead><tr>"
            + "".join(f"<th>{escape(h)}</th>" for h in head)
            + f"</tr></thead>\n<tbody>\n{rows}</tbody>\n</table>\n{note}")


def runs_table(report: dict[str, Any]) -> Table:
    """The report's runs, numbered from 1 as ``--attempt RUN:ATTEMPT`` takes them."""
    return Table("Runs (RUN of --attempt RUN:ATTEMPT)",
                 ["run", "file", "run id", "column", "scene", "seed", "attempts", "captures"],
                 [[i, r["file"], r["id"], r["column"], r["scene"], r["seed"], r["attempts"],
                   r["captures"]] for i, r in enumerate(report["runs"], 1)])


def render_page(report: dict[str, Any], plots: Mapping[str, bytes],
                snapshot: tuple[str, str] | None = None) -> str:
    """The page: summary, plots (PNG bytes by file name), the viewer snapshot (``(relative
    href, caption)``: an inline frame and a link) and every table."""
    cols = report["columns"]
    parts = ["<!DOCTYPE html>\n<html lang=en>\n<head><meta charset=utf-8>",
             "<title>ega report</title>", f"<style>{CSS}</style></head>\n<body>",
             "<h1>ega report</h1>",
             f"<p>{len(report['runs'])} runs from {len(report['files'])} file(s); columns: "
             f"{escape(', '.join(cols))}</p>", "<h2>Plots</h2>"]
    for name, png in plots.items():
        data = base64.b64encode(png).decode("ascii")
        title = escape(PLOT_TITLES.get(name, name))
        parts.append(f'<figure><img alt="{title}" src="data:image/png;base64,{data}">'
                     f"<figcaption>{title} ({escape(name)})</figcaption></figure>")
    if snapshot is not None:
        href, caption = snapshot
        parts += ["<h2>Viewer snapshot</h2>",
                  f'<p>{escape(caption)} — <a href="{escape(href)}">open the viewer page</a> '
                  "(written beside this page; drag to rotate)</p>",
                  f'<iframe src="{escape(href)}" title="viewer snapshot"></iframe>']
    parts.append("<h2>Tables</h2>")
    parts += [table_html(t) for t in [*tables(report), runs_table(report)]]
    parts.append("</body>\n</html>\n")
    return "\n".join(parts)
