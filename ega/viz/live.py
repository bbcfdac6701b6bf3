"""A live meshcat viewer on 127.0.0.1: start the server, send it commands, end it with ``ega``.

:class:`LiveServer` starts ``python -m ega.viz.server`` in a process group of its own and makes
sure it ends with this process: :meth:`LiveServer.stop` runs at normal exit and after an uncaught
exception (``atexit``), on SIGTERM and SIGHUP (handlers that stop the server, then let the signal
take its usual effect) and on Ctrl-C (``KeyboardInterrupt`` unwinds to ``atexit``). The server
also exits by itself if this process dies without any clean-up (SIGKILL).
"""

from __future__ import annotations

import atexit
import os
import selectors
import signal
import subprocess
import sys
import threading
import time
from types import FrameType
from typing import Any

from ega.errors import EgaError

_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class LiveServer:
    """A running meshcat server (127.0.0.1 only) and a ZMQ client to it.

    Args:
        web_port, zmq_port: fixed ports, or None for the first free ones (7000…, 6000…).
        timeout: how long to wait for the server to start, and for each reply [s].
    """

    def __init__(self, web_port: int | None = None, zmq_port: int | None = None,
                 timeout: float = 20.0) -> None:
        self.timeout = timeout
        self._web_port = web_port
        cmd = [sys.executable, "-u", "-m", "ega.viz.server", "--parent-pid", str(os.getpid())]
        if web_port is not None:
            cmd += ["--web-port", str(web_port)]
        if zmq_port is not None:
            cmd += ["--zmq-port", str(zmq_port)]
        self.process = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
        self._stopped = False
        atexit.register(self.stop)
        self._previous: dict[int, Any] = {}
        if threading.current_thread() is threading.main_thread():
            for sig in _SIGNALS:
                self._previous[sig] = signal.signal(sig, self._on_signal)
        try:
            self.zmq_url, self.web_url = self._read_urls()
        except BaseException:
            self.stop()
            raise
        import zmq

        self._socket: Any = zmq.Context.instance().socket(zmq.REQ)
        self._socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.connect(self.zmq_url)

    @property
    def pid(self) -> int:
        """The server's process id (also its process group id)."""
        return self.process.pid

    def _read_urls(self) -> tuple[str, str]:
        assert self.process.stdout is not None
        fd = self.process.stdout.fileno()
        found: dict[str, str] = {}
        buffer = b""
        deadline = time.monotonic() + self.timeout
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while len(found) < 2:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    raise EgaError(f"the meshcat server did not start within {self.timeout} s")
                chunk = os.read(fd, 4096)
                if not chunk:
                    self.process.wait(self.timeout)
                    hint = (f"is port {self._web_port} in use?" if self._web_port is not None
                            else "is meshcat installed?")
                    raise EgaError("the meshcat server exited at start with status "
                                   f"{self.process.returncode} ({hint})")
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                for line in lines:
                    key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                    if key in ("zmq_url", "web_url"):
                        found[key] = value
        return found["zmq_url"], found["web_url"]

    # --- commands --------------------------------------------------------------------------

    def send_packed(self, kind: str, path: str, data: bytes) -> None:
        """Send one packed meshcat command (the three frames meshcat's Visualizer sends)."""
        import zmq

        if self._stopped:
            raise EgaError("the meshcat server was stopped")
        self._socket.send_multipart([kind.encode(), path.encode(), data])
        try:
            reply = self._socket.recv()
        except zmq.Again:
            raise EgaError(f"the meshcat server did not answer within {self.timeout} s") \
                from None
        if reply != b"ok":
            raise EgaError(f"the meshcat server refused {kind} {path}: {reply.decode()}")

    def visualizer(self) -> Any:
        """A ``meshcat.Visualizer`` connected to this server (to draw more by hand)."""
        import meshcat

        return meshcat.Visualizer(zmq_url=self.zmq_url)

    # --- life cycle ------------------------------------------------------------------------

    def alive(self) -> bool:
        """True while the server process runs."""
        return not self._stopped and self.process.poll() is None

    def stop(self) -> None:
        """End the server's process group (SIGTERM, then SIGKILL after 2 s); idempotent."""
        if self._stopped:
            return
        self._stopped = True
        sock = getattr(self, "_socket", None)
        if sock is not None:
            sock.close(linger=0)
        for kill in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(self.process.pid, kill)
            except ProcessLookupError:
                break
            try:
                self.process.wait(2.0)
                break
            except subprocess.TimeoutExpired:
                continue
        if self.process.stdout is not None:
            self.process.stdout.close()
        atexit.unregister(self.stop)
        if threading.current_thread() is threading.main_thread():
            for sig, handler in self._previous.items():
                if handler is not None and signal.getsignal(sig) == self._on_signal:
                    signal.signal(sig, handler)

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        previous = self._previous.get(signum, signal.SIG_DFL)
        self.stop()
        if callable(previous):
            previous(signum, frame)
        elif previous != signal.SIG_IGN:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
