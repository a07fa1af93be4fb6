"""The classroom's web server: one tornado application (tornado comes with meshcat; no other web
framework) on 127.0.0.1 (or the address asked for), on the port asked for or the next free one.
The page (viewer/classroom_page.py) calls:

    GET  /?token=T        the page          GET  /api/status      what runs, the parse, messages
    POST /api/scene       {seed, setting}   POST /api/plan        {command, preset, discriminator}
    POST /api/execute     {}                POST /api/cancel      {}: stop the plan or execution
    POST /api/parse       {command}         GET  /page/N          the N-th view (a lesson-style page)
    GET  /api/live        the running execution's newest frame: the arm's and objects' poses, its phase
    GET  /instructor?token=I   the instructor's page   GET /api/instructor/status: a row per student
    POST /api/instructor/demo  {seed, setting, objects, command}: every student gets them

Who may call (toolkit/trust.py): every request must name this server in its `Host` (a
DNS-rebinding page cannot), a browser's POST must come from this server's own page (`Origin`),
and every call must carry the server's token: the `?token=` of the printed URL, which the page
keeps as a cookie (SameSite=Strict, so another site's requests never carry it) and sends as the
`X-Token` header.  The instructor's calls carry the instructor's own token (the second printed
URL); the students' token does not open them, nor theirs the students'.  POST bodies are
`application/json` only, checked field by field (fields.py).

Each browser is a student with a session of its own (room.Room): the page's `toolkit_student`
cookie (or an `X-Student` header) names it.  A session runs one action at a time (a second is
refused with a message); the room runs as many at once as the machine has cores, and the rest
wait their turn, each told its place.  The server starts no child processes.
"""

import json
import time

import tornado.web

from .. import config as C
from ..language.command import MAX_CHARS
from ..options import free_port
from ..planning.settings import ALL_PRESETS
from ..trust import host_allowed, local_hosts, new_token, origin_allowed, token_matches
from ..viewer import classroom_page, instructor_page
from . import fields, instructor
from .room import Full
from .session import DISCRIMINATORS, Busy
from .worlds import SETTINGS

SHOWN_FIRST = (C.SHOWN_OBJECT_SET,) + tuple(s for s in C.OBJECT_SETS if s != C.SHOWN_OBJECT_SET)  # the menu's order

COOKIE = "toolkit_token"
INSTRUCTOR_COOKIE = "toolkit_instructor"
STUDENT = "toolkit_student"
CLOSE_ABOVE = 1024 * 1024  # our choice: a body this large is not read at all (the connection is closed)


class Guarded(tornado.web.RequestHandler):
    """Host, token, Origin and Content-Type checked before any handler runs."""

    cookie, token_of = COOKIE, "token"  # the cookie and the setting that hold this handler's token

    def prepare(self):
        s = self.application.settings
        if not host_allowed(self.request.host, s["hosts"]):
            self._refuse(403, "this server answers only at " + ", ".join(sorted(s["hosts"])))
        given = self.get_query_argument("token", None) or self.request.headers.get("X-Token")
        if not token_matches(given or self.get_cookie(self.cookie), s[self.token_of]):
            self._refuse(403, "open the URL the classroom printed: it carries the token")
        if self.request.method == "POST":
            if not origin_allowed(self.request.headers.get("Origin"), s["hosts"]):
                self._refuse(403, "requests from another web page are refused")
            kind = self.request.headers.get("Content-Type", "").split(";")[0].strip().lower()
            if kind != "application/json":
                self._refuse(415, "send the body as application/json")
            if len(self.request.body) > fields.MAX_BODY:
                self._refuse(413, f"the body is {len(self.request.body)} bytes; at most {fields.MAX_BODY} are read")

    def _refuse(self, code, message):
        self.set_status(code)
        self.set_header("Content-Type", "application/json")
        self.finish(json.dumps({"error": message}))
        raise tornado.web.Finish()

    @property
    def session(self):
        student = self.request.headers.get("X-Student") or self.get_cookie(STUDENT)
        session = self.application.settings["room"].session(student, self.request.remote_ip)
        session.state.set(active=time.monotonic())
        return session

    def reply(self, fn):
        try:
            out = fn()
        except Busy as e:
            self.set_status(409)
            out = {"error": str(e)}
        except Full as e:
            self.set_status(429)
            out = {"error": str(e)}
        except (ValueError, RuntimeError) as e:
            self.set_status(400)
            out = {"error": str(e)}
        self.set_header("Content-Type", "application/json")
        self.write(json.dumps(out))

    def fields(self, call):
        return fields.read(call, self.request.body)


class Index(Guarded):
    def get(self):
        token = self.application.settings["token"]
        self.set_cookie(COOKIE, token, httponly=True, samesite="Strict")
        if not self.get_cookie(STUDENT):
            self.set_cookie(STUDENT, new_token(), httponly=True, samesite="Strict")
        page = classroom_page.render(ALL_PRESETS, DISCRIMINATORS, tuple(SETTINGS), MAX_CHARS, SHOWN_FIRST)
        self.write(page)


class InstructorGuarded(Guarded):
    cookie, token_of = INSTRUCTOR_COOKIE, "instructor"


class InstructorPage(InstructorGuarded):
    def get(self):
        self.set_cookie(INSTRUCTOR_COOKIE, self.application.settings["instructor"], httponly=True, samesite="Strict")
        self.write(instructor_page.render(tuple(SETTINGS), SHOWN_FIRST, MAX_CHARS))


class InstructorStatus(InstructorGuarded):
    def get(self):
        self.reply(lambda: {"students": instructor.rows(self.application.settings["room"])})


class InstructorDemo(InstructorGuarded):
    def post(self):
        room = self.application.settings["room"]
        self.reply(lambda: {"students": instructor.demo(room, **self.fields("demo"))})


class Status(Guarded):
    def get(self):
        self.reply(lambda: self.session.status())


class Scene(Guarded):
    def post(self):
        self.reply(lambda: self.session.new_scene(**self.fields("scene")))


class Plan(Guarded):
    def post(self):
        self.reply(lambda: self.session.start_plan(**self.fields("plan")))


class Parse(Guarded):
    def post(self):
        self.reply(lambda: self.session.parse_only(**self.fields("parse")))


class Execute(Guarded):
    def post(self):
        self.reply(lambda: self.session.start_execute(**self.fields("execute")))


class Cancel(Guarded):
    def post(self):
        self.reply(lambda: self.session.cancel(**self.fields("cancel")))


class Live(Guarded):
    def get(self):
        self.reply(lambda: self.session.live_view())


class Page(Guarded):
    def get(self, n):
        try:
            page = self.session.page(int(n))
        except (ValueError, RuntimeError):
            raise tornado.web.HTTPError(404) from None
        if page is None:
            raise tornado.web.HTTPError(404)
        self.write(page)


ROUTES = [
    (r"/", Index),
    (r"/api/status", Status),
    (r"/api/scene", Scene),
    (r"/api/plan", Plan),
    (r"/api/execute", Execute),
    (r"/api/cancel", Cancel),
    (r"/api/parse", Parse),
    (r"/api/live", Live),
    (r"/page/(\d{1,9})", Page),
    (r"/instructor", InstructorPage),
    (r"/api/instructor/status", InstructorStatus),
    (r"/api/instructor/demo", InstructorDemo),
]


def make_app(room, token: str, hosts: frozenset) -> tornado.web.Application:
    return tornado.web.Application(ROUTES, room=room, token=token, instructor=room.instructor, hosts=hosts)


def serve(room, start_port: int, token: str, address: str = "127.0.0.1"):
    """Listen on `address` (the next free port from start_port); returns (server, port)."""
    p = free_port(start_port, address)
    app = make_app(room, token, local_hosts(p, address))
    server = app.listen(p, address=address, max_body_size=CLOSE_ABOVE)
    return server, p


def url(address: str, port: int, token: str, path: str = "/") -> str:
    host = f"[{address}]" if ":" in address else address
    return f"http://{host}:{port}{path}?token={token}"
