"""The recorder: meshcat's command language without a server, static HTML, replay."""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest
import umsgpack

from ega.errors import EgaError
from ega.viz import SceneRecording, scene, shapes
from ega.viz.recording import VIEWER_JS


def small() -> SceneRecording:
    rec = SceneRecording()
    shapes.draw_box(rec, "/ega/objects/a", (0.1, 0.2, 0.3), (1.0, 0.0, 0.0, 1.0))
    shapes.draw_segments(rec, "/ega/primitives", np.zeros((2, 3)), np.ones((2, 3)), (0, 1, 0))
    rec.set_property("/Grid", "visible", False)
    return rec


def test_commands_are_meshcats_own_and_kept_in_a_tree() -> None:
    rec = small()
    assert rec.paths() == ["/ega/objects/a", "/ega/primitives"]
    assert rec.children("/ega") == ["objects", "primitives"]
    cmds = [umsgpack.unpackb(p) for p in rec.packed_commands()]
    assert [c["type"] for c in cmds] == ["set_object", "set_transform", "set_object",
                                         "set_property"]
    box = cmds[0]["object"]
    assert box["geometries"][0]["type"] == "BoxGeometry"
    assert box["geometries"][0]["width"] == pytest.approx(0.1)
    assert box["materials"][0]["color"] == 0xFF0000
    assert cmds[3] == {"type": "set_property", "path": "/Grid", "property": "visible",
                       "value": False}


def test_set_object_resets_properties_and_delete_removes_a_subtree() -> None:
    rec = small()
    rec.set_property("/ega/primitives", "visible", False)
    shapes.draw_segments(rec, "/ega/primitives", np.zeros((1, 3)), np.ones((1, 3)), (0, 0, 1))
    assert len(rec.packed_commands()) == 4
    rec.delete("/ega/objects")
    assert not rec.has("/ega/objects/a") and rec.has("/ega/primitives")


def test_bad_paths_and_transforms_are_one_line_errors() -> None:
    rec = SceneRecording()
    with pytest.raises(EgaError, match="absolute"):
        rec.set_property("ega/x", "visible", True)
    with pytest.raises(EgaError, match="4x4"):
        rec.set_transform("/ega/x", np.eye(3))


def test_sink_sees_every_command_as_recorded() -> None:
    seen: list[tuple[str, str]] = []
    rec = SceneRecording(sink=lambda kind, path, data: seen.append((kind, path)))
    scene.draw_floor(rec)
    rec.delete("/ega/floor")
    assert seen == [("set_object", "/ega/floor"), ("set_transform", "/ega/floor"),
                    ("set_property", "/Grid"), ("delete", "/ega/floor")]


def test_replay_into_a_live_target_and_into_a_meshcat_visualizer_window() -> None:
    rec = small()

    class Target:
        def __init__(self) -> None:
            self.frames: list[tuple[str, str, bytes]] = []

        def send_packed(self, kind: str, path: str, data: bytes) -> None:
            self.frames.append((kind, path, data))

    target = Target()
    assert rec.replay(target) == 4
    assert [f[2] for f in target.frames] == rec.packed_commands()

    class Window:
        def __init__(self) -> None:
            self.sent: list[dict] = []

        def send(self, command) -> None:  # what meshcat.Visualizer.window.send receives
            self.sent.append(command.lower())

    class Vis:
        window = Window()

    rec.replay(Vis)
    assert [umsgpack.packb(c) for c in Vis.window.sent] == rec.packed_commands()
    with pytest.raises(EgaError, match="cannot replay"):
        rec.replay(object())


def test_static_html_is_self_contained() -> None:
    rec = small()
    page = rec.static_html(title="t")
    assert VIEWER_JS.read_text(encoding="utf-8")[:200] in page
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", page))
    assert urls <= {"http://www.w3.org/1999/xhtml"}, urls  # an XML namespace, never fetched
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)',
                       page)
    assert [base64.b64decode(b) for b in blobs] == rec.packed_commands()
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=", page)
