"""`classroom`: a live page for a class: choose a scene, type a command, watch the plan, run the arm.

    python -m toolkit classroom            # prints http://127.0.0.1:PORT/

One tornado server (tornado comes with meshcat; no other web framework), on 127.0.0.1 only,
on --port or the next free port after it.  The page (viewer/classroom_page.py) calls:

    GET  /                the page          GET  /api/status      what runs, the parse, messages
    POST /api/scene       {seed, setting}   POST /api/plan        {command, preset, discriminator}
    POST /api/execute     {}                GET  /page/N          the N-th view (a lesson-style page)
    POST /api/parse       {command}: the parse as typed, or what is wrong with it

The work happens in classroom_session.Session: one scene, one planner and one robot, one action
at a time (a second is refused with a message).  The server starts no child processes; it
stops on Ctrl-C and SIGTERM.
"""

import json
import signal
import sys
from typing import TYPE_CHECKING

from ..options import port
from ..planning.settings import EXTRA_PRESETS, PRESETS
from . import COMMANDS

if TYPE_CHECKING:
    from .classroom_session import Session

EXAMPLE = "put the red mug left of the yellow box"


def add_commands(sub):
    c = sub.add_parser("classroom", help=COMMANDS["classroom"][1])
    c.add_argument("--port", type=port, default=8080, help="the page's port (the next free one from here)")
    c.add_argument("--seed", type=int, default=0, help="the first scene's seed")
    c.add_argument("--checkpoints", default=None, help="the models' folder (default: the shipped checkpoints/)")
    c.set_defaults(fn=main)


def make_app(session: "Session"):
    import tornado.web

    from ..viewer import classroom_page
    from .classroom_session import DISCRIMINATORS, SETTINGS, Busy

    class Base(tornado.web.RequestHandler):
        def reply(self, fn):
            try:
                out = fn()
            except Busy as e:
                self.set_status(409)
                out = {"error": str(e)}
            except (ValueError, RuntimeError) as e:
                self.set_status(400)
                out = {"error": str(e)}
            self.set_header("Content-Type", "application/json")
            self.write(json.dumps(out))

        def body(self):
            try:
                return json.loads(self.request.body or b"{}")
            except json.JSONDecodeError:
                raise ValueError("the request's body is not JSON") from None

    class Index(tornado.web.RequestHandler):
        def get(self):
            self.write(classroom_page.render(PRESETS + EXTRA_PRESETS, DISCRIMINATORS, tuple(SETTINGS), EXAMPLE))

    class Status(Base):
        def get(self):
            self.reply(session.status)

    class Scene(Base):
        def post(self):
            b = self.body()
            self.reply(lambda: session.new_scene(int(b.get("seed", 0)), b.get("setting", "counter")))

    class Plan(Base):
        def post(self):
            b = self.body()
            self.reply(lambda: session.start_plan(str(b.get("command", "")), b.get("preset", "full_lf100"),
                                                  b.get("discriminator", DISCRIMINATORS[0])))  # fmt: skip

    class Parse(Base):
        def post(self):
            b = self.body()
            self.reply(lambda: session.parse_only(str(b.get("command", ""))))

    class Execute(Base):
        def post(self):
            self.reply(session.start_execute)

    class Page(tornado.web.RequestHandler):
        def get(self, n):
            if int(n) not in session.pages:
                raise tornado.web.HTTPError(404)
            self.write(session.pages[int(n)])

    return tornado.web.Application(
        [(r"/", Index), (r"/api/status", Status), (r"/api/scene", Scene), (r"/api/plan", Plan),
         (r"/api/execute", Execute), (r"/api/parse", Parse), (r"/page/(\d+)", Page)]
    )  # fmt: skip


def serve(session: "Session", start_port: int):
    """Listen on 127.0.0.1 (the next free port from start_port); returns (server, port)."""
    from ..viewer.meshcat_viewer import free_port

    p = free_port(start_port)
    server = make_app(session).listen(p, address="127.0.0.1")
    return server, p


def main(a):
    import tornado.ioloop

    from .classroom_session import Session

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


def bench(scenes: int, checkpoints: str | None = None) -> dict:
    """`bench classroom`: from a warm server (models loaded, scene made), a typed command's time to
    its first drawn iteration and to its final placement, over `scenes` scenes, through the HTTP API
    as the page uses it."""
    import asyncio
    import threading
    import time
    import urllib.request

    import numpy as np
    import tornado.ioloop

    from .classroom_session import Session

    session, box, ready = Session(checkpoints, 0), {}, threading.Event()

    def run():
        asyncio.set_event_loop(asyncio.new_event_loop())
        box["server"], box["port"] = serve(session, 8480)
        box["loop"] = tornado.ioloop.IOLoop.current()
        ready.set()
        box["loop"].start()

    threading.Thread(target=run, daemon=True).start()
    ready.wait()
    url = f"http://127.0.0.1:{box['port']}/api/"

    def call(path, body=None):
        data = None if body is None else json.dumps(body).encode()
        with urllib.request.urlopen(urllib.request.Request(url + path, data)) as r:
            return json.loads(r.read())

    rows = []
    for s in range(scenes):
        names = [o["name"] for o in call("scene", {"seed": s})["objects"]]
        command = f"put the {names[0]} {('left of', 'in front of', 'right of', 'behind')[s % 4]} the {names[1]}"
        page0, t0 = call("status")["page"], time.perf_counter()
        call("plan", {"command": command})
        first = None
        while True:
            st = call("status")
            if first is None and st["page"] > page0:
                first = time.perf_counter() - t0
            if not st["running"]:
                break
            time.sleep(0.01)
        found = "every step found" in st["message"]
        rows.append({"command": command, "seen_first_s": first, "seen_final_s": time.perf_counter() - t0,
                     **st["timing"], "found": found})  # fmt: skip
    box["loop"].add_callback(box["loop"].stop)

    def med(k):
        return float(np.median([r[k] for r in rows if r.get(k) is not None]))

    return {"scenes": scenes, "first_iteration_s_median": med("first_iteration_s"), "final_s_median": med("final_s"),
            "seen_first_s_median": med("seen_first_s"), "seen_final_s_median": med("seen_final_s"),
            "first_iteration_s_max": max(r.get("first_iteration_s", 0) for r in rows), "rows": rows}  # fmt: skip
