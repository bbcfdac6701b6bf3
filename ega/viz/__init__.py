"""meshcat visual debugging: scenes recorded offline (static HTML) or streamed live.

- :class:`SceneRecording` — meshcat commands in a path tree, :meth:`~SceneRecording.static_html`,
  :meth:`~SceneRecording.replay`;
- :mod:`ega.viz.scene` — the drawing functions and the named paths (``/ega/objects/<name>`` …);
- :class:`RunViewer` — what ``ega view`` and ``ega run --viz`` show;
- :class:`LiveServer` — meshcat's server on 127.0.0.1 only, ended with this process.

Importing this package imports meshcat (about 0.4 s); the CLI imports it only when it is used.
"""

from ega.viz.live import LiveServer
from ega.viz.recording import SceneRecording
from ega.viz.robot import RobotVisual
from ega.viz.viewer import RunViewer

__all__ = ["LiveServer", "RobotVisual", "RunViewer", "SceneRecording"]
