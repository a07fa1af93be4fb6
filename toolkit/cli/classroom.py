"""`classroom`: a live page for a class: choose a scene, type a command, watch the plan, run the arm.

    python -m toolkit classroom            # prints http://127.0.0.1:PORT/

The server (toolkit/classroom/server.py) listens on 127.0.0.1 only, on --port or the next free port
after it, and stops on Ctrl-C and SIGTERM.
"""

import signal
import sys

from ..options import port
from . import COMMANDS
from .shared import add_models


def add_commands(sub):
    c = sub.add_parser("classroom", help=COMMANDS["classroom"][1])
    c.add_argument("--port", type=port, default=8080, help="the page's port (the next free one from here)")
    c.add_argument("--seed", type=int, default=0, help="the first scene's seed")
    add_models(c)
    c.set_defaults(fn=main)


def main(a):
    import tornado.ioloop

    from ..classroom.server import serve
    from ..classroom.session import Session

    print("loading the models and the first scene ...", file=sys.stderr)
    session = Session(a.checkpoints, a.seed)
    server, p = serve(session, a.port)
    print(f"classroom: http://127.0.0.1:{p}/  (Ctrl-C to stop)", flush=True)
    loop = tornado.ioloop.IOLoop.current()

    def stop(*_):
        loop.add_callback_from_signal(loop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    try:
        loop.start()
    finally:
        server.stop()
    print("classroom stopped", file=sys.stderr)
