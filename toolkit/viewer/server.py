"""Run meshcat's ZMQ/websocket bridge on 127.0.0.1 with chosen ports, as the viewer's own child process.

    python -m toolkit.viewer.server --web-port 7000 --zmq-url ipc:///tmp/toolkit-viewer-x/zmq --parent PID

It answers only requests whose Host is 127.0.0.1 or localhost on its web port, and its websocket
only pages from there (toolkit/trust.py): no other web page, and no DNS-rebinding one, can read or
draw the scene.  It stops by itself when its parent is gone (however the parent ended, a SIGKILL included): every
WATCH seconds it checks that the process that started it still is its parent.
"""

import argparse
import os
import sys

from ..trust import host_allowed, local_hosts, origin_allowed

WATCH = 0.5  # our choice: seconds between checks that the parent still runs


def _guard(zmqserver, hosts):
    """Refuse (403) meshcat's pages and websocket for any Host, and the websocket for any Origin,
    that is not this server on loopback."""
    import tornado.web

    def prepare(self):
        if not host_allowed(self.request.host, hosts):
            raise tornado.web.HTTPError(403, "this viewer answers on 127.0.0.1 and localhost only")

    zmqserver.StaticFileHandlerNoCache.prepare = prepare
    zmqserver.WebSocketHandler.prepare = prepare
    zmqserver.WebSocketHandler.check_origin = lambda self, origin: origin_allowed(origin, hosts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--web-port", type=int, required=True)
    ap.add_argument("--zmq-url", required=True, help="the channel the viewer sends on (an ipc:// socket)")
    ap.add_argument("--parent", type=int, default=None, help="stop when this process is no longer our parent")
    a = ap.parse_args()
    import tornado.ioloop
    import tornado.web
    from meshcat.servers import zmqserver

    _guard(zmqserver, local_hosts(a.web_port))
    listen = tornado.web.Application.listen

    def loopback_listen(self, port, address="127.0.0.1", **kw):  # meshcat's bridge binds all interfaces
        return listen(self, port, address="127.0.0.1", **kw)

    tornado.web.Application.listen = loopback_listen
    bridge = zmqserver.ZMQWebSocketBridge(zmq_url=a.zmq_url, host="127.0.0.1", port=a.web_port)
    if a.parent is not None:

        def orphaned():
            if os.getppid() != a.parent:
                os._exit(0)

        tornado.ioloop.PeriodicCallback(orphaned, WATCH * 1000).start()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()


if __name__ == "__main__":
    sys.exit(main())
