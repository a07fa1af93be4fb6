"""Run meshcat's ZMQ/websocket bridge on 127.0.0.1 with chosen ports, as the viewer's own child process.

    python -m toolkit.viewer.server --web-port 7000 --zmq-port 8000 --parent PID

It stops by itself when its parent is gone (however the parent ended, a SIGKILL included): every
WATCH seconds it checks that the process that started it still is its parent.
"""

import argparse
import os
import sys

WATCH = 0.5  # our choice: seconds between checks that the parent still runs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--web-port", type=int, required=True)
    ap.add_argument("--zmq-port", type=int, required=True)
    ap.add_argument("--parent", type=int, default=None, help="stop when this process is no longer our parent")
    a = ap.parse_args()
    import tornado.ioloop
    import tornado.web
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    listen = tornado.web.Application.listen

    def loopback_listen(self, port, address="127.0.0.1", **kw):  # meshcat's bridge binds all interfaces
        return listen(self, port, address="127.0.0.1", **kw)

    tornado.web.Application.listen = loopback_listen
    bridge = ZMQWebSocketBridge(zmq_url=f"tcp://127.0.0.1:{a.zmq_port}", host="127.0.0.1", port=a.web_port)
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
