"""The colour legend: an HTML overlay on the viewer page, built from :mod:`ega.viz.colors`.

meshcat has no 2D overlay API, so the legend is plain HTML put into the page itself: the static
export (:meth:`ega.viz.recording.SceneRecording.static_html`) and the page our live server
serves (:mod:`ega.viz.server`). It is a ``<details>`` box in the bottom-left corner (click its
title to fold it), one swatch per entry of the tables the drawing uses, so it cannot drift.
"""

from __future__ import annotations

import html

from numpy.typing import ArrayLike

from ega.viz.colors import (
    CAMERA_COLOR,
    EGA_COLORS,
    EGA_NAMES,
    OUTCOME_COLORS,
    TRAJECTORY_COLOR,
    VERDICT_COLORS,
)
from ega.viz.shapes import hex_color

LEGEND_ID = "ega-legend"

Entry = tuple[str, tuple[float, float, float]]


def legend_sections() -> list[tuple[str, list[Entry]]]:
    """(title, [(label, RGB in [0, 1])]) per group: every colour the drawing gives meaning."""
    return [
        ("hypothesis: EGA type", [(f"{k} {EGA_NAMES.get(k, '')}".strip(), c)
                                  for k, c in EGA_COLORS.items()]),
        ("hypothesis: filter verdict (not evaluated: EGA colour)",
         list(VERDICT_COLORS.items())),
        ("attempt outcome (sphere)", list(OUTCOME_COLORS.items())),
        ("other", [("executed TCP path", TRAJECTORY_COLOR),
                   ("camera frustums", CAMERA_COLOR)]),
    ]


def css_color(rgb: ArrayLike) -> str:
    """``#rrggbb`` of an RGB colour in [0, 1] (the value meshcat's materials get)."""
    return f"#{hex_color(rgb):06x}"


STYLE = (f"#{LEGEND_ID} {{position: fixed; left: 6px; bottom: 6px; z-index: 10; "
         "max-width: 330px; max-height: 90vh; overflow-y: auto; padding: 3px 7px; "
         "background: rgba(255, 255, 255, 0.85); border: 1px solid #999; border-radius: 4px; "
         "font: 11px/1.3 sans-serif; color: #222;}\n"
         f"#{LEGEND_ID} summary {{cursor: pointer; font-weight: bold;}}\n"
         f"#{LEGEND_ID} h4 {{margin: 4px 0 1px; font-size: 11px;}}\n"
         f"#{LEGEND_ID} .it {{display: inline-block; margin-right: 9px; white-space: nowrap;}}\n"
         f"#{LEGEND_ID} .sw {{display: inline-block; width: 10px; height: 10px; "
         "margin-right: 3px; vertical-align: -1px; border: 1px solid #555;}")


def legend_html(open_: bool = True) -> str:
    """The legend as an HTML fragment (its own ``<style>``); ``open_``: unfolded at first."""
    parts = [f"<style>\n{STYLE}\n</style>\n",
             f'<details id="{LEGEND_ID}"{" open" if open_ else ""}><summary>legend</summary>']
    for title, entries in legend_sections():
        parts.append(f"<h4>{html.escape(title)}</h4><div>")
        for label, rgb in entries:
            parts.append(f'<span class="it"><span class="sw" style="background:'
                         f'{css_color(rgb)}"></span>{html.escape(label.replace("_", " "))}'
                         "</span>")
        parts.append("</div>")
    parts.append("</details>\n")
    return "".join(parts)


def with_legend(page: str, open_: bool = True) -> str:
    """``page`` (an HTML document) with :func:`legend_html` just before its ``</body>``."""
    at = page.rfind("</body>")
    if at < 0:
        return page + legend_html(open_)
    return page[:at] + legend_html(open_) + page[at:]
