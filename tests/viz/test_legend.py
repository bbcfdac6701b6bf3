"""The legend lists every colour the drawing uses, on the static page and the live one."""

from __future__ import annotations

import urllib.request
from html.parser import HTMLParser

import numpy as np

from ega.outcome import LABELS
from ega.robot.filters import NOT_EVALUATED, VERDICTS
from ega.viz import LiveServer, RunViewer, scene
from ega.viz.colors import (
    CAMERA_COLOR,
    EGA_COLORS,
    OUTCOME_COLORS,
    TRAJECTORY_COLOR,
    VERDICT_COLORS,
)
from ega.viz.legend import LEGEND_ID, css_color, legend_html, with_legend


class _Swatches(HTMLParser):
    """(colour, label) of each swatch inside the legend element."""

    def __init__(self) -> None:
        super().__init__()
        self.inside = False
        self.swatches: list[tuple[str, str]] = []
        self._colour: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id") == LEGEND_ID:
            self.inside = True
        if self.inside and a.get("class") == "sw":
            self._colour = (a.get("style") or "").split("background:")[1].strip()

    def handle_data(self, data: str) -> None:
        if self._colour is not None and data.strip():
            self.swatches.append((self._colour, data.strip()))
            self._colour = None

    def handle_endtag(self, tag: str) -> None:
        if tag == "details":
            self.inside = False


def swatches(page: str) -> list[tuple[str, str]]:
    parser = _Swatches()
    parser.feed(page)
    return parser.swatches


def test_the_legend_has_one_swatch_per_colour_table_entry() -> None:
    found = swatches(legend_html())
    tables = [*EGA_COLORS.values(), *VERDICT_COLORS.values(), *OUTCOME_COLORS.values(),
              TRAJECTORY_COLOR, CAMERA_COLOR]
    assert len(found) == len(tables)
    assert [c for c, _ in found] == [css_color(c) for c in tables]
    labels = [label for _, label in found]
    for name in [*VERDICT_COLORS, *OUTCOME_COLORS]:
        assert name.replace("_", " ") in labels
    assert "4 pinch from the side" in labels and "1 encompass" in labels


def test_every_colour_the_drawing_gives_is_in_the_legend() -> None:
    legend = {c for c, _ in swatches(legend_html())}
    # every verdict and outcome the library produces has a colour of its own
    assert set(VERDICT_COLORS) == set(VERDICTS) - {NOT_EVALUATED}
    assert set(OUTCOME_COLORS) == set(LABELS)
    types = np.array(sorted(EGA_COLORS))
    drawn = list(scene.hypothesis_colors(types))
    drawn += list(scene.hypothesis_colors(np.ones(len(VERDICTS), int), list(VERDICTS)))
    drawn += [scene.outcome_color(label) for label in LABELS]
    assert {css_color(c) for c in drawn} <= legend


def test_static_page_and_live_page_carry_the_legend() -> None:
    page = RunViewer().static_html()
    assert len(swatches(page)) == len(swatches(legend_html())) > 15
    assert swatches(RunViewer().static_html(legend=False)) == []
    assert swatches(with_legend("<html><body></body></html>")) == swatches(legend_html())
    with LiveServer() as server:
        with urllib.request.urlopen(server.web_url, timeout=10) as reply:
            live = reply.read().decode("utf-8")
    assert swatches(live) == swatches(legend_html())
    assert "main.min.js" in live and "viewer.connect()" in live  # still meshcat's page
