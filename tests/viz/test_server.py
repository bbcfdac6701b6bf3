"""The live server listens on 127.0.0.1 only and never outlives ``ega``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO

import pytest

from ega.viz import LiveServer

LISTEN = "0A"


def listening(port: int) -> set[str]:
    """Local addresses (hex, as in /proc/net/tcp*) with a listening socket on ``port``."""
    out: set[str] = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            addr, hexport = fields[1].rsplit(":", 1)
            if fields[3] == LISTEN and int(hexport, 16) == port:
                out.add(addr)
    return out


def port_of(url: str) -> int:
    return int(url.rsplit(":", 1)[1].split("/")[0])


def gone(pid: int, within: float = 8.0) -> bool:
    """True once ``pid`` no longer exists (or is a zombie nobody has reaped yet)."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        if state == "Z":
            return True
        time.sleep(0.1)
    return False


def children_running(parent: int, module: str = "ega.viz.server") -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == parent and module in cmd:
            pids.append(int(entry.name))
    return pids


pytestmark = pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")


def test_web_and_zmq_ports_are_bound_to_localhost_only() -> None:
    with LiveServer() as server:
        web, zmq = port_of(server.web_url), port_of(server.zmq_url)
        assert server.web_url.startswith("http://127.0.0.1:")
        for port in (web, zmq):
            assert listening(port) == {"0100007F"}, listening(port)  # 127.0.0.1, no 0.0.0.0/::
        pid = server.pid
    assert gone(pid)
    assert listening(web) == set()


def test_only_requests_addressed_to_localhost_are_answered() -> None:
    import http.client

    def status(port: int, host: str, origin: str | None = None) -> int:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        headers = {"Host": host} if origin is None else {"Host": host, "Origin": origin}
        conn.request("GET", "/static/", headers=headers)
        code = conn.getresponse().status
        conn.close()
        return code

    with LiveServer() as server:
        web = port_of(server.web_url)
        assert status(web, f"127.0.0.1:{web}") == 200
        assert status(web, f"localhost:{web}") == 200
        for rebound in (f"evil.example:{web}", "attacker.test", f"127.0.0.1.evil.example:{web}"):
            assert status(web, rebound) == 404, rebound
        local = f"127.0.0.1:{web}"
        assert status(web, local, f"http://localhost:{web}") == 200
        for origin in ("http://evil.example", f"http://127.0.0.1.evil.example:{web}", "null"):
            assert status(web, local, origin) == 404, origin


@pytest.mark.parametrize(("host", "origin", "local"), [
    ("127.0.0.1:7000", None, True), ("localhost", "http://127.0.0.1:7000", True),
    ("LOCALHOST:7000", None, True), ("evil.example", None, False), (None, None, False),
    ("127.0.0.1:7000", "https://evil.example", False), ("[::1]:7000", None, False),
])
def test_is_local_reads_host_and_origin(host, origin, local) -> None:
    from ega.viz.server import is_local

    assert is_local(host, origin) is local


def test_stop_is_idempotent_and_refuses_more_commands() -> None:
    server = LiveServer()
    server.stop()
    server.stop()
    assert not server.alive()
    with pytest.raises(Exception, match="stopped"):
        server.send_packed("set_property", "/Grid", b"")


def _as_a_background_job() -> None:
    """The child starts with SIGINT ignored, as a background job of a non-interactive shell
    does (how CI runs the suite): Python then installs no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def first_line(stream: IO[str], wanted: Callable[[str], bool], timeout: float) -> str:
    """The first line a child prints to ``stream`` that is ``wanted``, read for at most
    ``timeout`` [s]; "" when the stream ends or the time is up first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = stream.readline()
        if not line:
            break
        if wanted(line):
            return line
    return ""


def start_view(tmp_path: Path) -> tuple[subprocess.Popen, int, str]:
    """``ega view`` (live) on a one-object scene, started with SIGINT ignored; returns it, its
    server's pid and the URL."""
    proc = subprocess.Popen([sys.executable, "-m", "ega.cli", "view", "single:box_medium",
                             "--backend", "oracle", "--max-hypotheses", "20"],
                            stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            preexec_fn=_as_a_background_job)
    assert proc.stdout is not None
    line = first_line(proc.stdout, lambda text: text.startswith("meshcat viewer: "), 60)
    url = line.split()[2] if line else ""
    assert url.startswith("http://127.0.0.1:"), (url, proc.stderr.read() if proc.poll() else "")
    servers = children_running(proc.pid)
    assert len(servers) == 1
    return proc, servers[0], url


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_ega_view_takes_its_server_down_on_ctrl_c_and_sigterm(tmp_path: Path, sig) -> None:
    proc, server_pid, url = start_view(tmp_path)
    assert listening(port_of(url)) == {"0100007F"}
    proc.send_signal(sig)
    # read both pipes while waiting: a child blocked on a full stderr pipe never exits
    out, err = proc.communicate(timeout=30)
    assert gone(server_pid), f"server {server_pid} survived {sig.name} of ega view"
    if sig == signal.SIGINT:
        assert proc.returncode == 0 and "stopped" in out, err[-2000:]
    else:
        assert proc.returncode == -signal.SIGTERM


def test_server_exits_by_itself_when_its_parent_is_killed(tmp_path: Path) -> None:
    script = textwrap.dedent("""
        import time
        from ega.viz import LiveServer
        s = LiveServer()
        print(s.pid, flush=True)
        time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    server_pid = int(proc.stdout.readline())
    os.kill(proc.pid, signal.SIGKILL)  # no atexit, no handlers
    proc.wait(10)
    assert gone(server_pid, within=5.0)


def test_exception_exit_stops_the_server() -> None:
    script = textwrap.dedent("""
        from ega.viz import LiveServer
        s = LiveServer()
        print(s.pid, flush=True)
        raise RuntimeError("boom")
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 1 and "boom" in proc.stderr
    assert gone(int(proc.stdout.split()[0]), within=3.0)


def test_ega_run_viz_wait_keeps_the_page_until_ctrl_c(tmp_path: Path) -> None:
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "ega.cli", "run", "--embodiment",
                             "rx60_parallel", "--scene", "single:box_medium", "--attempts", "1",
                             "--backend", "oracle", "--memory", str(tmp_path / "m.db"),
                             "--viz-wait"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path, preexec_fn=_as_a_background_job)
    assert proc.stderr is not None
    waiting = first_line(proc.stderr, lambda text: "stays open after the run" in text, 120)
    assert waiting.startswith("meshcat viewer: http://127.0.0.1:"), (waiting, proc.poll())
    assert waiting.strip().endswith("(Ctrl-C to stop)")
    url = waiting.split()[2]
    time.sleep(1.0)
    assert proc.poll() is None, "ega run exited although --viz-wait"
    servers = children_running(proc.pid)
    assert len(servers) == 1
    with urllib.request.urlopen(url, timeout=10) as reply:
        assert b"ega-legend" in reply.read()  # the page is still served, after the run
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err[-2000:]
    assert "memory: " in out  # the run's summary came before the wait
    assert gone(servers[0])
