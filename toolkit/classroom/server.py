"""The classroom's web server: one tornado application (tornado comes with meshcat; no other web
framework) on 127.0.0.1, on the port asked for or the next free one after it.  The page
(viewer/classroom_page.py) calls:

    GET  /                the page          GET  /api/status      what runs, the parse, messages
    POST /api/scene       {seed, setting}   POST /api/plan        {command, preset, discriminator}
    POST /api/execute     {}                GET  /page/N          the N-th view (a lesson-style page)
    POST /api/parse       {command}: the parse as typed, or what is wrong with it

The work happens in session.Session: one scene, one planner and one robot, one action at a time (a
second is refused with a message).  The server starts no child processes.
"""

import json

import tornado.web

from ..options import free_port
from ..planning.settings import EXTRA_PRESETS, PRESETS
from ..viewer import classroom_page
from .session import DISCRIMINATORS, SETTINGS, Busy

EXAMPLE = "put the red mug left of the yellow box"


class Base(tornado.web.RequestHandler):
    @property
    def session(self):
        return self.application.settings["session"]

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
        self.reply(self.session.status)


class Scene(Base):
    def post(self):
        b = self.body()
        self.reply(lambda: self.session.new_scene(int(b.get("seed", 0)), b.get("setting", "counter")))


class Plan(Base):
    def post(self):
        b = self.body()
        command, planner = str(b.get("command", "")), b.get("preset", "full_lf100")
        self.reply(lambda: self.session.start_plan(command, planner, b.get("discriminator", DISCRIMINATORS[0])))


class Parse(Base):
    def post(self):
        b = self.body()
        self.reply(lambda: self.session.parse_only(str(b.get("command", ""))))


class Execute(Base):
    def post(self):
        self.reply(self.session.start_execute)


class Page(Base):
    def get(self, n):
        if int(n) not in self.session.pages:
            raise tornado.web.HTTPError(404)
        self.write(self.session.pages[int(n)])


ROUTES = [
    (r"/", Index),
    (r"/api/status", Status),
    (r"/api/scene", Scene),
    (r"/api/plan", Plan),
    (r"/api/execute", Execute),
    (r"/api/parse", Parse),
    (r"/page/(\d+)", Page),
]


def make_app(session) -> tornado.web.Application:
    return tornado.web.Application(ROUTES, session=session)


def serve(session, start_port: int):
    """Listen on 127.0.0.1 (the next free port from start_port); returns (server, port)."""
    p = free_port(start_port)
    server = make_app(session).listen(p, address="127.0.0.1")
    return server, p
