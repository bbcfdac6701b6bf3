"""``python -m ega.viz.server``: meshcat's ZMQ/WebSocket bridge, bound to 127.0.0.1 only.

meshcat 0.3.2's own server binds its web port on every interface (tornado's ``app.listen(port)``
without an address) and outlives its parent. This one listens on 127.0.0.1 (web and ZMQ),
answers only requests whose Host header is ``127.0.0.1`` or ``localhost`` and whose Origin
header, when there is one, names one of them too (any other name — a DNS-rebinding page, a
cross-site script or WebSocket — gets 404) and exits by itself when its parent process goes
away (polled every 0.5 s), besides the parent's own clean-up (:class:`ega.viz.live.LiveServer`).

The page at ``/static/`` is meshcat's own with the colour legend (:mod:`ega.viz.legend`).

Prints ``zmq_url=…`` and ``web_url=…`` on stdout, one line each, once it is listening.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

HOST = "127.0.0.1"
ALLOWED_HOSTS = r"(127\.0\.0\.1|localhost)"
"""Host headers the web server answers (a regex on the host without its port): a page of
another site that rebinds its DNS name to 127.0.0.1 sends its own name and gets 404."""


def is_local(host: str | None, origin: str | None) -> bool:
    """The Host header (``name[:port]``) names this machine (:data:`ALLOWED_HOSTS`) and the
    Origin header, if any (``scheme://name[:port]``), does too."""
    import re
    from urllib.parse import urlsplit

    def local(name: str | None) -> bool:
        return name is not None and re.fullmatch(ALLOWED_HOSTS, name) is not None

    if not local(urlsplit(f"//{host or ''}").hostname):
        return False
    return origin is None or local(urlsplit(origin).hostname)


def _LocalRequest() -> Any:
    """A tornado routing matcher of :func:`is_local` requests."""
    from tornado.routing import Matcher

    class LocalRequest(Matcher):  # type: ignore[misc]
        def match(self, request: Any) -> dict[str, Any] | None:
            headers = request.headers
            return {} if is_local(headers.get("Host"), headers.get("Origin")) else None

    return LocalRequest()


def index_page() -> str:
    """meshcat's ``index.html`` (the live viewer page) with the colour legend."""
    from meshcat.servers.zmqserver import VIEWER_HTML, VIEWER_ROOT

    from ega.viz.legend import with_legend

    with open(os.path.join(VIEWER_ROOT, VIEWER_HTML), encoding="utf-8") as f:
        return with_legend(f.read())


def _index_handler() -> Any:
    """A tornado handler of :func:`index_page` (not cached, like meshcat's static files)."""
    from tornado.web import RequestHandler

    page = index_page()

    class IndexHandler(RequestHandler):  # type: ignore[misc]
        def get(self) -> None:
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.set_header("Cache-Control", "no-store, no-cache, must-revalidate, max-age=0")
            self.write(page)

    return IndexHandler


def make_bridge(web_port: int | None = None, zmq_port: int | None = None) -> Any:
    """A meshcat ``ZMQWebSocketBridge`` whose web server listens on :data:`HOST` only
    (``None`` ports: the first free one from meshcat's defaults 7000 / 6000)."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        def send_scene(self, websocket: Any) -> None:
            """meshcat's, with the animations last: sent first (meshcat keeps them at the
            root), they would bind to objects not drawn yet, on a page opened later."""
            from meshcat.servers.tree import walk

            animations = []
            for node in walk(self.tree):
                for data in (node.object, *node.properties, node.transform):
                    if data is not None:
                        websocket.write_message(data, binary=True)
                if node.animation is not None:
                    animations.append(node.animation)
            for data in animations:
                websocket.write_message(data, binary=True)

        def make_app(self) -> Any:
            from tornado.routing import PathMatches, Rule
            from tornado.web import _ApplicationRouter

            app = super().make_app()
            # meshcat's page with the colour legend (ega.viz.legend) in place of its own
            index = Rule(PathMatches(r"/static/(?:index\.html)?"), _index_handler())
            app.wildcard_router.rules.insert(0, app.wildcard_router.process_rule(index))
            # only requests addressed to this machine by name, from a page of this machine,
            # reach the viewer (DNS rebinding, cross-site requests)
            app.default_router = _ApplicationRouter(
                app, [Rule(_LocalRequest(), app.wildcard_router)])
            listen = app.listen

            def listen_local(port: int, **kwargs: Any) -> Any:
                return listen(port, address=HOST, **kwargs)

            app.listen = listen_local
            return app

    zmq_url = None if zmq_port is None else f"tcp://{HOST}:{zmq_port}"
    return LocalBridge(zmq_url=zmq_url, host=HOST, port=web_port)


def main(argv: list[str] | None = None) -> None:
    """Run the bridge until killed or until ``--parent-pid`` is no longer our parent."""
    parser = argparse.ArgumentParser(prog="python -m ega.viz.server", description=__doc__)
    parser.add_argument("--web-port", type=int, default=None)
    parser.add_argument("--zmq-port", type=int, default=None)
    parser.add_argument("--parent-pid", type=int, default=None,
                        help="exit when this process is no longer the parent")
    args = parser.parse_args(argv)
    import tornado.ioloop

    bridge = make_bridge(args.web_port, args.zmq_port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    if args.parent_pid is not None:
        def orphaned() -> None:
            if os.getppid() != args.parent_pid:
                os._exit(0)

        tornado.ioloop.PeriodicCallback(orphaned, 500).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    sys.exit(0)


if __name__ == "__main__":
    main()
