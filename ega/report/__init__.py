"""``ega report``: the paper's tables (§5.3, Tables 1–5) and plots from episodic memories.

- :func:`build_report` — the ``ega.report/1`` document (:mod:`ega.report.tables`);
- :func:`render` — its text tables (:mod:`ega.report.text`);
- :func:`write_plots` — PNG plots (:mod:`ega.report.plots`, matplotlib with Agg);
- :func:`render_page` — the one-page HTML report (:mod:`ega.report.html`);
- :func:`attempt_scene` — one stored attempt rebuilt for the viewer (:mod:`ega.report.snapshot`).
"""

from ega.report.html import render_page
from ega.report.plots import write_plots
from ega.report.snapshot import attempt_scene
from ega.report.tables import OBJECT_RULE, build_report, load_runs
from ega.report.text import render

__all__ = ["OBJECT_RULE", "attempt_scene", "build_report", "load_runs", "render", "render_page",
           "write_plots"]
