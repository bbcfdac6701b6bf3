"""`ega report` plots and `--html`: the charts draw the tables' numbers, the page holds every
table's figures and the plots, opens offline, and shows the chosen attempt in the viewer."""

from __future__ import annotations

import base64
import io
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from ega.behaviour.exploration import Exploration, RunConfig
from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli
from ega.report import build_report
from ega.report.html import render_page, runs_table
from ega.report.plots import funnel_rows, render_plots, success_rows
from ega.report.snapshot import attempt_scene, default_attempt, parse_attempt
from ega.report.tables import FUNNEL, wilson
from ega.report.text import tables
from tests.bench.test_report_columns import add_run


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """Two embodiments, no simulation: a report with several grasp types and objects."""
    path = tmp_path_factory.mktemp("synthetic") / "m.db"
    with EpisodicMemory(path) as mem:
        add_run(mem, "rx60_parallel", "single:cup@0",
                [(3, "successful", "held", "cup"), (1, "collision", "collision", None),
                 (3, "unsuccessful", "none", None)])
        add_run(mem, "armar3", "single:cup@0",
                [(4, "successful", "held", "cup"), (3, "unstable", "slipped", None),
                 (4, "successful", "held", "box_small")])
    return build_report([path])


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """One real run of two attempts (world states stored)."""
    path = tmp_path_factory.mktemp("simulated") / "m.db"
    Exploration(RunConfig(embodiment="rx60_parallel", backend="oracle", attempts=2, seed=2,
                          memory=str(path))).run()
    return path


def test_plots_are_pngs_of_a_readable_size(synthetic):
    plots = render_plots(synthetic)
    assert set(plots) == {"funnel.png", "success_by_ega.png", "success_by_object.png",
                          "outcomes_by_ega.png", "outcomes_by_object.png",
                          "outcomes_by_scene.png"}
    for name, png in plots.items():
        image = Image.open(io.BytesIO(png))
        assert image.format == "PNG", name
        width, height = image.size
        assert 400 <= width <= 2000 and 150 <= height <= 2000, (name, image.size)
        image.verify()


def test_the_funnel_chart_draws_table_1(synthetic, monkeypatch):
    """The bars' lengths are Table 1's counts (captured from matplotlib, not read off pixels)."""
    import matplotlib.axes

    drawn: list[list[float]] = []
    barh = matplotlib.axes.Axes.barh

    def spy(self, y, width, *args, **kwargs):
        drawn.append([float(w) for w in width])
        return barh(self, y, width, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "barh", spy)
    from ega.report.plots import _funnel

    _funnel(synthetic)
    table1 = next(t for t in tables(synthetic) if t.title.startswith("Table 1"))
    by_label = {row[0]: row[1:] for row in table1.rows}
    rows = funnel_rows(synthetic)
    assert [label for label, _ in rows] == [r[0] for r in table1.rows[1:len(FUNNEL)]]
    for j, col in enumerate(synthetic["columns"]):
        assert drawn[j] == [float(by_label[label][j]) for label, _ in rows]
        assert sum(drawn[j]) == synthetic["funnel"][col]["hypotheses"]  # every verdict once
    assert any(w > 0 for bars in drawn for w in bars)


def closed_form_wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval written out, to check scipy's against."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5 / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def test_success_intervals_are_wilson(synthetic):
    rows = success_rows(synthetic, "outcomes_by_ega")
    armar = dict((r[0], r) for r in rows["armar3"])
    assert armar["EGA 4"][4:] == (2, 2) and armar["EGA 3"][4:] == (0, 1)
    for table in rows.values():
        for _, share, lo, hi, ok, n in table:
            assert share == ok / n and lo <= share <= hi
            assert (lo, hi) == pytest.approx(closed_form_wilson(ok, n), abs=1e-6)
    objects = success_rows(synthetic, "outcomes_by_object")
    assert {r[0] for r in objects["armar3"]} == set(synthetic["outcomes_by_object"]["armar3"])
    assert wilson(0, 0) == (0.0, 1.0)


class _Page(HTMLParser):
    """The links (src, href) and the tables (rows of cell texts) of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        self.links += [v for k, v in attrs if k in ("src", "href") and v is not None]
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell))
            self._cell = None


def test_the_page_holds_every_table_and_plot_offline(synthetic):
    plots = render_plots(synthetic)
    page = render_page(synthetic, plots, ("m-run1-attempt1.html", "run 1, attempt 1"))
    parser = _Page()
    parser.feed(page)
    shown = [*tables(synthetic), runs_table(synthetic)]
    assert parser.tables == [t.cells() for t in shown]  # every figure, in its row and column
    assert all(t.title in page for t in shown)
    assert "<td>34-100%</td>" in page  # Wilson interval of 2 of 2 successful (EGA 4)
    images = [x for x in parser.links if x.startswith("data:image/png;base64,")]
    assert sorted(base64.b64decode(x.split(",", 1)[1]) for x in images) == sorted(plots.values())
    assert not [x for x in parser.links if re.match(r"\s*(https?:)?//", x)]
    assert set(parser.links) - set(images) == {"m-run1-attempt1.html"}


def test_cli_writes_the_page_and_the_attempt_snapshot(simulated, tmp_path):
    out = tmp_path / "report.html"
    result = CliRunner().invoke(cli, ["report", str(simulated), "--html", str(out),
                                      "--attempt", "1:2"])
    assert result.exit_code == 0, result.output
    snap = tmp_path / "report-run1-attempt2.html"
    assert f"snapshot: {snap} (run 1 (file {simulated}, run id 1), attempt 2: " in result.stdout
    assert f"page: {out} (" in result.stdout
    parser = _Page()
    parser.feed(out.read_text())
    assert "report-run1-attempt2.html" in parser.links
    viewer = snap.read_text()
    assert "MeshCat.Viewer" in viewer and not re.search(r"src=[\"']?https?:", viewer)
    with EpisodicMemory(simulated) as mem:
        labels = [a["label"] for a in mem.attempts()]
    assert f"attempt 2: {labels[1]}" in result.stdout


def test_the_snapshot_starts_from_the_state_before_the_attempt(simulated):
    rep = build_report([simulated])
    with EpisodicMemory(simulated) as mem:
        first = mem.db.execute("SELECT world_state FROM attempts ORDER BY seq").fetchone()[0]
        labels = [a["label"] for a in mem.attempts()]
    scene = attempt_scene(rep, 1, 2)
    assert np.array_equal(scene.world.get_state(), np.frombuffer(first, "<f8"))
    assert scene.label == labels[1] and scene.primitives is not None
    assert len(scene.verdicts) == len(scene.grasps) > 0
    assert scene.verdicts.count("accepted") >= 1 and scene.tcp.shape == (4, 4)
    ok = [k for k, lab in enumerate(labels, 1) if lab == "successful"]
    assert default_attempt(rep) == ((1, ok[0]) if ok else (1, 1))


@pytest.mark.parametrize("args, message", [
    (["--html", "{out}", "--attempt", "2:1"], "--attempt: 2:1: no run 2: the report has runs 1..1"),
    (["--html", "{out}", "--attempt", "1:0"], "--attempt: 1:0: expected RUN:ATTEMPT"),
    (["--attempt", "1:1"], "--attempt needs --html"),
])
def test_wrong_attempts_are_one_line(simulated, tmp_path, args, message):
    args = [a.replace("{out}", str(tmp_path / "r.html")) for a in args]
    result = CliRunner().invoke(cli, ["report", str(simulated), *args])
    assert result.exit_code == 2 and message in result.stderr
    assert not (tmp_path / "r.html").exists()


def test_parse_attempt():
    assert parse_attempt("3:12") == (3, 12)


def test_attempt_none_writes_the_page_only(simulated, tmp_path):
    out = tmp_path / "r.html"
    result = CliRunner().invoke(cli, ["report", str(simulated), "--html", str(out), "--attempt",
                                      "none"])
    assert result.exit_code == 0, result.output
    assert "snapshot:" not in result.stdout and f"page: {out} (" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.html"]
    assert "<iframe" not in out.read_text()
