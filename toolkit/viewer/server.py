"""Run meshcat's ZMQ/websocket bridge on 127.0.0.1 with chosen ports (started as our own subprocess).

    python -m toolkit.meshcat_server --web-port 7000 --zmq-port 6000
"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--web-port", type=int, required=True)
    ap.add_argument("--zmq-port", type=int, required=True)
    a = ap.parse_args()
    import tornado.web
    from meshcat.servers.zmqserver import ZMQWebSocketBridge
    listen = tornado.web.Application.listen

    def loopback_listen(self, port, address="127.0.0.1", **kw):   # meshcat's bridge binds all interfaces
        return listen(self, port, address="127.0.0.1", **kw)

    tornado.web.Application.listen = loopback_listen
    bridge = ZMQWebSocketBridge(zmq_url=f"tcp://127.0.0.1:{a.zmq_port}", host="127.0.0.1", port=a.web_port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()


if __name__ == "__main__":
    sys.exit(main())
