""":class:`RunViewer`: what ``ega view`` and ``ega run --viz`` show, recorded or live.

The run loop (:class:`ega.behaviour.exploration.Exploration`) calls :meth:`RunViewer.capture` after
each look and :meth:`RunViewer.attempt` after each executed grasp; everything goes into one
:class:`~ega.viz.recording.SceneRecording` (and, when live, straight to the meshcat server).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.errors import EgaError
from ega.geometry.oppositions import Oppositions
from ega.primitives import PrimitiveSet
from ega.viz import scene
from ega.viz.legend import legend_html
from ega.viz.recording import SceneRecording
from ega.viz.robot import RobotVisual


def _resolve(embodiment: Any) -> Any:
    if isinstance(embodiment, str):
        from ega.plugins.manager import get_plugin_manager

        return get_plugin_manager().embodiments.get(embodiment).factory()
    return embodiment


class RunViewer:
    """Draws captures, hypotheses and attempts; records them, and streams them when live.

    Args:
        embodiment: the robot to draw (an embodiment or its registered name), or None.
        server: a :class:`~ega.viz.live.LiveServer` to stream to, or None to only record.
        max_hypotheses: draw at most this many hypotheses per capture (best first; None: all).
    """

    def __init__(self, embodiment: Any = None, server: Any = None,
                 max_hypotheses: int | None = 500) -> None:
        self.embodiment = _resolve(embodiment)
        self.server = server
        self.recording = SceneRecording(sink=None if server is None else server.send_packed)
        self.max_hypotheses = max_hypotheses
        self.robot_visual = None if self.embodiment is None else RobotVisual.of(self.embodiment)
        self._world: Any = None
        self._grasps: Oppositions | None = None
        self._filtered: Any = None
        self._attempts = 0
        self._framed = False
        self._q_capture: NDArray[np.float64] | None = None
        self.animate = True
        """Animate the robot through each attempt (:meth:`attempt_waypoints`)."""

    @classmethod
    def live(cls, embodiment: Any = None, web_port: int | None = None,
             max_hypotheses: int | None = 500) -> RunViewer:
        """A viewer streaming to a new meshcat server on 127.0.0.1 (see :attr:`url`); the
        server ends with this process or with :meth:`close`."""
        from ega.viz.live import LiveServer

        return cls(embodiment, LiveServer(web_port=web_port), max_hypotheses)

    def serve(self, web_port: int | None = None) -> str:
        """Start a live server (127.0.0.1), send it everything recorded so far and stream from
        now on; returns its URL."""
        from ega.viz.live import LiveServer

        if self.server is None:
            self.server = LiveServer(web_port=web_port)
            self.recording.replay(self.server)
            self.recording.sink = self.server.send_packed
        return str(self.server.web_url)

    @property
    def url(self) -> str | None:
        """The live viewer's address (``http://127.0.0.1:PORT/static/``), or None."""
        return None if self.server is None else self.server.web_url

    # --- what the run loop calls -----------------------------------------------------------

    def capture(self, world: Any, primitives: PrimitiveSet | None = None,
                grasps: Oppositions | None = None, filtered: Any = None) -> None:
        """One look: the world (floor, objects where they are now, the robot at its current
        configuration, the cameras), and optionally the primitives and contours perceived, the
        grasps (best first) and the filters' result on them (``FilterResult``: colours by
        verdict)."""
        self._world = world
        scene.draw_world(self.recording, world)
        scene.draw_cameras(self.recording, world.rig.calibration)
        q = self.world_configuration(world)
        self._q_capture = q
        if q is not None:
            self.robot(q)
        if primitives is not None:
            self.primitives(primitives)
        if grasps is not None:
            verdicts = None if filtered is None else [str(v) for v in filtered.verdict]
            self.hypotheses(grasps, verdicts)
        self._filtered = filtered
        occupancy = getattr(filtered, "occupancy", None)
        if occupancy is not None:
            scene.draw_occupancy(self.recording, occupancy)
        if not self._framed:
            pts = [o.pose()[:3, 3] for o in world.objects]
            ws = getattr(self.embodiment, "workspace", None)
            if ws is not None:
                pts += list(np.asarray(ws, float))
            scene.default_view(self.recording, np.array(pts).reshape(-1, 3))
            self._framed = True

    def attempt(self, grasp: int | ArrayLike | None, outcome: Any,
                trajectory: ArrayLike | None = None) -> None:
        """One executed attempt: its TCP path and its outcome as a coloured marker.

        Args:
            grasp: index into the last :meth:`capture`'s grasps, a (4, 4) TCP pose, or None.
            outcome: the sensed label (``"successful"`` …, an ``Outcome``, or an
                ``AttemptResult``, whose ``label`` is used).
            trajectory: (K, n) joint path [rad], (K, 4, 4) TCP poses or (K, 3) TCP positions
                [m]; default: the filter's planned path to the approach pose of ``grasp``, then
                straight to the grasp.
        """
        label = getattr(outcome, "label", outcome)
        label = str(getattr(label, "value", label))
        tcp = self._grasp_pose(grasp)
        given = trajectory
        if trajectory is None and isinstance(grasp, (int, np.integer)) and self._filtered \
                is not None and int(grasp) in getattr(self._filtered, "paths", {}):
            trajectory = self._filtered.paths[int(grasp)]
        path = self.tcp_path(trajectory) if trajectory is not None else np.zeros((0, 3))
        if tcp is not None:
            path = np.vstack([path, tcp[:3, 3]])
        if len(path) == 0:
            raise EgaError("an attempt needs a grasp or a trajectory to draw")
        scene.draw_attempt(self.recording, path, label, None if tcp is None else tcp[:3, 3],
                           index=self._attempts)
        self._attempts += 1
        q = None
        if self._world is not None:  # objects and robot as the attempt left them
            scene.draw_objects(self.recording, self._world)
            q = self.world_configuration(self._world)
            if q is not None:
                self.robot(q)
        if self.animate and self.robot_visual is not None:
            waypoints = self.attempt_waypoints(given, trajectory, tcp, q)
            if waypoints is not None:
                from ega.viz.animation import joint_frames, robot_animation

                self.recording.set_animation(robot_animation(
                    self.robot_visual, joint_frames(waypoints)))

    def attempt_waypoints(self, given: ArrayLike | None, planned: ArrayLike | None,
                          tcp: NDArray[np.float64] | None,
                          end: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
        """(K, n) arm waypoints [rad] the attempt's animation moves through: a ``given``
        (K, n) joint path as it is; else from the configuration at the capture, along the
        ``planned`` path to the approach pose, IK to the grasp ``tcp`` and to the lift above
        it (``ExecutionConfig.lift_height``), then to ``end`` (the arm after the attempt).
        None when there is nothing to move through."""
        n = len(getattr(self.embodiment, "arm_joints", ()))
        if given is not None:
            g = np.asarray(given, float)
            return g if g.ndim == 2 and g.shape[1] == n and len(g) >= 2 else None
        from ega.execution.executor import ExecutionConfig

        points = [] if self._q_capture is None else [self._q_capture]
        if planned is not None:
            points += list(np.asarray(planned, float).reshape(-1, n))
        kin = getattr(self.embodiment, "kinematics", None)
        if tcp is not None and kin is not None and points:
            lift = tcp.copy()
            lift[2, 3] += ExecutionConfig().lift_height
            for target in (tcp, lift):
                res = kin.ik(target, seed=points[-1], max_attempts=1)
                if res.success:
                    points.append(np.asarray(res.q, float))
        if end is not None:
            points.append(end)
        return np.array(points) if len(points) >= 2 else None

    # --- pieces ----------------------------------------------------------------------------

    def primitives(self, prims: PrimitiveSet) -> None:
        """The primitives (``/ega/primitives``), contours (``/ega/contours``) and the seen
        surface (``/ega/surface``, when the backend gives one)."""
        scene.draw_primitives(self.recording, prims)
        scene.draw_contours(self.recording, prims)
        scene.draw_surface(self.recording, prims)

    def hypotheses(self, grasps: Oppositions, verdicts: Sequence[str] | None = None) -> int:
        """Gripper glyphs of ``grasps`` (best first), by EGA type or verdict; returns the
        number drawn (at most ``max_hypotheses``)."""
        self._grasps = grasps
        return scene.draw_hypotheses(self.recording, grasps, verdicts, self.max_hypotheses)

    def robot(self, q: ArrayLike, other: Mapping[str, float] | None = None) -> None:
        """The robot at arm configuration ``q`` [rad] (``other`` URDF joints by name)."""
        if self.robot_visual is None:
            raise EgaError("this viewer has no embodiment: cannot draw a robot")
        self.robot_visual.draw(self.recording, q, other)

    def world_configuration(self, world: Any) -> NDArray[np.float64] | None:
        """The arm joints' positions in a MuJoCo ``world`` [rad] (joints matched by name,
        whatever the attach prefix), or None without an embodiment or a robot there."""
        if self.embodiment is None or getattr(world, "robot", None) is None:
            return None
        m = world.model
        names = [m.joint(j).name for j in range(m.njnt)]
        q = []
        for joint in self.embodiment.arm_joints:
            hits = [j for j, n in enumerate(names) if n == joint or n.endswith("/" + joint)]
            if not hits:
                return None
            q.append(world.data.qpos[m.jnt_qposadr[hits[0]]])
        return np.array(q)

    def tcp_path(self, trajectory: ArrayLike, per_segment: int = 8) -> NDArray[np.float64]:
        """(K, 3) TCP positions [m] of a joint path (through the embodiment's kinematics,
        ``per_segment`` samples per waypoint pair), TCP poses or positions."""
        t = np.asarray(trajectory, float)
        if t.ndim == 3 and t.shape[1:] == (4, 4):
            return t[:, :3, 3]
        if t.ndim != 2:
            raise EgaError(f"a trajectory is (K, n) joints, (K, 4, 4) or (K, 3); got {t.shape}")
        kin = getattr(self.embodiment, "kinematics", None)
        if kin is None or t.shape[1] != len(getattr(self.embodiment, "arm_joints", ())):
            if t.shape[1] == 3:
                return t
            raise EgaError(f"a {t.shape[1]}-joint trajectory needs an embodiment with "
                           f"{t.shape[1]} arm joints and kinematics")
        s = np.linspace(0.0, 1.0, per_segment, endpoint=False)
        dense = [a + (b - a) * u for a, b in zip(t[:-1], t[1:], strict=True) for u in s]
        dense.append(t[-1])
        return np.array([kin.fk(q)[:3, 3] for q in dense])

    def _grasp_pose(self, grasp: int | ArrayLike | None) -> NDArray[np.float64] | None:
        if grasp is None:
            return None
        if isinstance(grasp, (int, np.integer)):
            if self._grasps is None or not 0 <= int(grasp) < len(self._grasps):
                n = 0 if self._grasps is None else len(self._grasps)
                raise EgaError(f"grasp index {grasp} is not one of the {n} grasps of the last "
                               "capture")
            return self._grasps.tcp[int(grasp)]
        T = np.asarray(grasp, float)
        if T.shape != (4, 4):
            raise EgaError(f"a grasp is an index or a 4x4 TCP pose, got shape {T.shape}")
        return T

    # --- output ----------------------------------------------------------------------------

    def static_html(self, legend: bool = True) -> str:
        """The recorded scene as one self-contained HTML page, with the colour legend."""
        return self.recording.static_html(overlay=legend_html() if legend else "")

    def save_html(self, path: str | Path, legend: bool = True) -> Path:
        """Write :meth:`static_html` to ``path``."""
        return self.recording.save_html(path, overlay=legend_html() if legend else "")

    def keep_open(self, message: str, echo: Callable[[str], Any] = print,
                  poll: float = 0.5) -> bool:
        """Keep the live page served until Ctrl-C: ``echo(message)``, sleep, then
        :meth:`close`. True after Ctrl-C, False when the server stopped by itself.

        Ctrl-C works even when this process started with SIGINT ignored (a background job
        of a non-interactive shell inherits SIG_IGN, and Python then installs no handler).
        """
        import signal
        import threading
        import time

        if self.server is None:
            raise EgaError("this viewer has no live server: nothing to keep open")
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            echo(message)
            while self.server.alive():
                time.sleep(poll)
            return False
        except KeyboardInterrupt:
            return True
        finally:
            self.close()

    def close(self) -> None:
        """Stop the live server, if any (the recording stays)."""
        if self.server is not None:
            self.server.stop()
