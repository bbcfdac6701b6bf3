"""A meshcat scene recorded without a server: commands in a path tree, static HTML, replay.

The recorder speaks meshcat's own command language: every call builds a
``meshcat.commands.SetObject / SetTransform / SetProperty / Delete`` command, lowers it to a dict
and packs it with ``umsgpack`` exactly as ``meshcat.Visualizer`` does. The packed commands are
kept in a tree that mirrors the one meshcat's server keeps (per node: the object, its properties,
its transform), so that

- :meth:`SceneRecording.static_html` writes the same self-contained page as the server's
  ``get_scene`` (meshcat's ``main.min.js`` inlined, the commands as base64 ``data:`` URLs),
  offline, with no server at all;
- :meth:`SceneRecording.replay` sends the same commands to a live viewer (an
  :class:`ega.viz.server.LiveServer` or any ``meshcat.Visualizer``);
- a ``sink`` given to the constructor receives every command as it is recorded (live updates).

Paths are absolute meshcat paths (``/ega/objects/cup``); poses are 4×4 world matrices [m].
"""

from __future__ import annotations

import base64
import html
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import umsgpack
from numpy.typing import ArrayLike

from ega.errors import EgaError

with warnings.catch_warnings():  # meshcat 0.3.2 imports the deprecated zmq.eventloop.ioloop
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat.commands as mc
    import meshcat.geometry as mg
    import meshcat.path

Sink = Callable[[str, str, bytes], None]
"""Receives (command type, path, packed command) — meshcat's three ZMQ frames."""

VIEWER_JS = Path(mg.__file__).parent / "viewer" / "dist" / "main.min.js"
"""meshcat's viewer bundle, inlined into static pages."""


class _Node:
    """One node of the recorded tree (like ``meshcat.servers.tree.TreeNode``)."""

    __slots__ = ("animation", "children", "object", "properties", "transform")

    def __init__(self) -> None:
        self.children: dict[str, _Node] = {}
        self.object: bytes | None = None
        self.properties: list[bytes] = []
        self.transform: bytes | None = None
        self.animation: bytes | None = None  # the root's: meshcat keeps one animation

    def walk(self, prefix: str = "") -> Iterator[tuple[str, _Node]]:
        yield prefix or "/", self
        for name, child in self.children.items():
            yield from child.walk(f"{prefix}/{name}")


class _Lowered:
    """A packed command dressed as a meshcat command (``.lower()``), for ``window.send``."""

    def __init__(self, data: dict[str, Any]) -> None:
        self.data = data

    def lower(self) -> dict[str, Any]:
        return self.data


class SupportsSend(Protocol):
    """What :meth:`SceneRecording.replay` can send to: ``send_packed(type, path, bytes)``."""

    def send_packed(self, kind: str, path: str, data: bytes) -> None: ...


def _split(path: str) -> list[str]:
    if not path.startswith("/"):
        raise EgaError(f"meshcat paths are absolute (start with '/'), got {path!r}")
    return [p for p in path.split("/") if p]


class SceneRecording:
    """A recorded meshcat scene (see the module docstring).

    Args:
        sink: called with every command as it is recorded (e.g. a live server's
            ``send_packed``); None to only record.
    """

    def __init__(self, sink: Sink | None = None) -> None:
        self.root = _Node()
        self.sink = sink
        self.command_count = 0

    # --- recording -------------------------------------------------------------------------

    def _node(self, path: str, create: bool = True) -> _Node | None:
        node = self.root
        for part in _split(path):
            if part not in node.children:
                if not create:
                    return None
                node.children[part] = _Node()
            node = node.children[part]
        return node

    def _emit(self, command: Any) -> bytes:
        data = command.lower()
        packed = umsgpack.packb(data)
        self.command_count += 1
        if self.sink is not None:
            self.sink(data["type"], data["path"], packed)
        return packed

    def set_object(self, path: str, geometry: Any, material: Any = None) -> None:
        """Put a meshcat geometry (with a material) or object at ``path``; its properties are
        reset, like meshcat's server does."""
        node = self._node(path)
        assert node is not None
        node.object = self._emit(mc.SetObject(geometry, material, meshcat.path.Path(
            tuple(_split(path)))))
        node.properties = []

    def set_transform(self, path: str, matrix: ArrayLike) -> None:
        """Pose of ``path`` in its parent's frame (4×4, [m])."""
        T = np.asarray(matrix, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise EgaError(f"{path}: a transform must be a finite 4x4 matrix, got {T.shape}")
        node = self._node(path)
        assert node is not None
        node.transform = self._emit(mc.SetTransform(T, meshcat.path.Path(tuple(_split(path)))))

    def set_property(self, path: str, key: str, value: Any) -> None:
        """A three.js property of ``path`` (``visible``, ``position`` …)."""
        node = self._node(path)
        assert node is not None
        node.properties.append(self._emit(mc.SetProperty(key, value, meshcat.path.Path(
            tuple(_split(path))))))

    def set_animation(self, command: dict[str, Any]) -> None:
        """A lowered meshcat ``set_animation`` command (:mod:`ega.viz.animation`); it replaces
        the earlier one, as in meshcat's server."""
        if command.get("type") != "set_animation":
            raise EgaError(f"not a set_animation command: {command.get('type')!r}")
        self.root.animation = self._emit(_Lowered(command))

    def delete(self, path: str) -> None:
        """Remove ``path`` and everything below it."""
        parts = _split(path)
        if not parts:
            self.root = _Node()
        else:
            parent = self._node("/" + "/".join(parts[:-1]), create=False)
            if parent is not None:
                parent.children.pop(parts[-1], None)
        self._emit(mc.Delete(meshcat.path.Path(tuple(parts))))

    # --- queries ---------------------------------------------------------------------------

    def has(self, path: str) -> bool:
        """True when ``path`` was recorded (with or without an object of its own)."""
        return self._node(path, create=False) is not None

    def children(self, path: str) -> list[str]:
        """Names of the children of ``path`` (empty when it does not exist)."""
        node = self._node(path, create=False)
        return [] if node is None else list(node.children)

    def object_at(self, path: str) -> dict[str, Any] | None:
        """The unpacked ``set_object`` command at ``path``, or None."""
        node = self._node(path, create=False)
        return None if node is None or node.object is None else umsgpack.unpackb(node.object)

    def paths(self) -> list[str]:
        """Every path that holds an object, in drawing order."""
        return [p for p, n in self.root.walk() if n.object is not None]

    def packed_commands(self) -> list[bytes]:
        """The scene as packed commands, in the order meshcat's ``get_scene`` emits them
        (per node, parents first: object, properties, transform), then the animation."""
        out: list[bytes] = []
        for _, node in self.root.walk():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
        if self.root.animation is not None:  # last: it binds to the objects drawn before it
            out.append(self.root.animation)
        return out

    # --- output ----------------------------------------------------------------------------

    def replay(self, target: Any) -> int:
        """Send the scene to a live viewer: anything with ``send_packed(type, path, bytes)``
        (:class:`ega.viz.server.LiveServer`) or a ``meshcat.Visualizer``. Returns the number of
        commands sent."""
        commands = self.packed_commands()
        for packed in commands:
            if hasattr(target, "send_packed"):
                data = umsgpack.unpackb(packed)
                target.send_packed(data["type"], data["path"], packed)
            elif hasattr(target, "window"):
                target.window.send(_Lowered(umsgpack.unpackb(packed)))
            else:
                raise EgaError(f"cannot replay into {type(target).__name__}: expected a "
                               "meshcat.Visualizer or an object with send_packed()")
        return len(commands)

    def static_html(self, title: str = "ega", overlay: str = "") -> str:
        """A self-contained HTML page of the scene (no network access needed to view it);
        ``overlay``: HTML put over the scene (the legend, :mod:`ega.viz.legend`)."""
        if not VIEWER_JS.is_file():
            raise EgaError(f"meshcat's viewer bundle is missing: {VIEWER_JS} (reinstall meshcat)")
        js = VIEWER_JS.read_text(encoding="utf-8")
        commands = "".join(
            'fetch("data:application/octet-binary;base64,'
            f'{base64.b64encode(p).decode("ascii")}")\n'
            "    .then(res => res.arrayBuffer())\n"
            "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
            for p in self.packed_commands())
        return (
            "<!DOCTYPE html>\n<html>\n<head><meta charset=utf-8>"
            f"<title>{html.escape(title)}</title></head>\n<body>\n"
            '<div id="meshcat-pane"></div>\n'
            f"<script>\n{js}\n</script>\n"
            '<script>\nvar viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));\n'
            f"{commands}</script>\n"
            "<style>body {margin: 0;} #meshcat-pane {width: 100vw; height: 100vh; "
            f"overflow: hidden;}}</style>\n{overlay}</body>\n</html>\n")

    def save_html(self, path: str | Path, title: str = "ega", overlay: str = "") -> Path:
        """Write :meth:`static_html` to ``path``; returns the path."""
        out = Path(path)
        try:
            out.write_text(self.static_html(title, overlay), encoding="utf-8")
        except OSError as exc:
            raise EgaError(f"{out}: cannot write the page: {exc.strerror}") from None
        return out
