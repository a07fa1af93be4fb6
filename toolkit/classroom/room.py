"""A class in one server: the models loaded once, a session per student, and a queue for the cores.

    room = Room(checkpoints, seed, cluster=None)   # the work here, or on a Dask cluster
    s = room.session(student)             # this browser's own scene, plan and execution
    with room.queue.turn(s): ...          # at most `slots` actions run at once; the rest wait in order

A student is the random id the page's cookie carries (server.py).  Each session makes its own
scene and keeps its own pages, so a student's page never changes because of another's click.
The work (scenes, plans, executions, example checks) runs as jobs (jobs.py) through the room's
JobService: in this process, or on a Dask cluster's workers, where `slots` is their threads.
"""

import contextlib
import re
import threading
import time

from .. import config as C
from ..fanout import JobService
from ..trust import new_token
from . import worlds
from .checks import Checks
from .limits import IDLE_MINUTES, JOINS_PER_MINUTE, MAX_STUDENTS

STUDENT_ID = re.compile(r"[A-Za-z0-9_-]{8,64}")  # what a student id may look like (new_token's alphabet)


class Full(RuntimeError):
    """No new session now: the room holds as many as it may, or one address opened too many."""


class Queue:
    """Actions in the order asked for, at most `slots` at once.  Background work (checking a scene's
    example) waits while any student's action waits, and holds at most slots - 1 (at least 1) slots,
    so a student's click never waits behind more than the actions before it."""

    def __init__(self, slots: int):
        self.slots, self.running, self.waiting = slots, 0, []
        self.later, self.running_later = [], 0  # background work: waiting, and running
        self.most_waiting = 0  # the longest the students' line has been
        self.changed = threading.Condition()

    def place(self, who, background: bool = False) -> int | None:
        """1 for the next to run, 2 after it, ...; None when `who` is not waiting (background: its
        place among the background work)."""
        line = self.later if background else self.waiting
        with self.changed:
            return line.index(who) + 1 if who in line else None

    def _may_run(self, who, background: bool) -> bool:
        if self.running >= self.slots:
            return False
        if not background:
            return self.waiting[0] is who
        return not self.waiting and self.later[0] is who and self.running_later < max(1, self.slots - 1)

    @contextlib.contextmanager
    def turn(self, who, stop: threading.Event | None = None, background: bool = False):
        """Wait for a free slot (first come, first served), hold it while the block runs."""
        line = self.later if background else self.waiting
        with self.changed:
            line.append(who)
            self.most_waiting = max(self.most_waiting, len(self.waiting))
            while not self._may_run(who, background):
                if stop is not None and stop.is_set():
                    line.remove(who)
                    self.changed.notify_all()
                    raise InterruptedError("cancelled while waiting")
                self.changed.wait(0.1)
            line.pop(0)
            self.running += 1
            self.running_later += background
            self.changed.notify_all()
        try:
            yield
        finally:
            with self.changed:
                self.running -= 1
                self.running_later -= background
                self.changed.notify_all()


class Room:
    """The class: its sessions, the queue, the example board and where the work runs (`cluster`:
    a Dask scheduler's address; None: this process).  Student k (from 0, in the order they join)
    starts on scene seed + k, and the scene of the student after is checked ahead."""

    def __init__(
        self,
        checkpoints=None,
        seed: int = 0,
        slots=None,
        user=None,
        objects=C.SHOWN_OBJECT_SET,
        cluster=None,
        students: int = MAX_STUDENTS,
        idle_minutes: float = IDLE_MINUTES,
        joins_per_minute: int = JOINS_PER_MINUTE,
    ):
        self.checkpoints, self.seed, self.user, self.objects = checkpoints, seed, user, objects
        self.students, self.idle_s, self.joins_per_minute = students, 60.0 * idle_minutes, joins_per_minute
        self.joins = {}  # address -> the times it opened a session, in the last minute
        self.jobs = JobService(cluster)
        if cluster is None:
            worlds.models(checkpoints)  # loaded now: a missing checkpoint is said at the start
        self.queue = Queue(slots or self.jobs.slots)
        self.checks = Checks(self)
        self.sessions, self.lock, self.joined = {}, threading.Lock(), 0
        self.instructor = new_token()  # the instructor's page's own token (instructor.py)
        self.checks.ahead(self.scene(seed))
        self.closing = threading.Event()
        threading.Thread(target=self._reap, daemon=True).start()

    def scene(self, seed: int) -> worlds.Scene:
        return worlds.Scene(seed, "counter", self.objects, self.user)

    def session(self, student: str, address: str = "127.0.0.1"):
        """The student's session, made (with its first scene, in its own thread) on their first call;
        refused where the room is full or `address` opened joins_per_minute sessions this minute."""
        from .session import Session

        if not STUDENT_ID.fullmatch(student or ""):
            raise ValueError("open the classroom's page first: it gives each browser its own session")
        joined = None
        with self.lock:
            if student not in self.sessions:
                if len(self.sessions) >= self.students:
                    raise Full(f"the classroom is full: {self.students} sessions at once; ask the instructor")
                now = time.monotonic()
                recent = self.joins[address] = [t for t in self.joins.get(address, []) if now - t < 60] + [now]
                if len(recent) > self.joins_per_minute:
                    recent.pop()
                    raise Full(f"{address} opened {self.joins_per_minute} sessions this minute: wait a minute")
                k, self.joined = self.joined, self.joined + 1
                self.sessions[student] = joined = Session(self, f"student {k + 1}", self.seed + k)
            session = self.sessions[student]
        if joined is not None:  # outside the room's lock: the board takes its own, then asks the room (checks.py)
            self.checks.ahead(self.scene(self.seed + k + 1))
        return session

    def _reap(self):
        """End the sessions idle longer than idle_s (their work stopped, their pages and views freed)."""
        while not self.closing.wait(min(30.0, max(0.5, self.idle_s / 4))):
            now = time.monotonic()
            with self.lock:
                idle = [k for k, s in self.sessions.items() if now - s.state.get("active") > self.idle_s]
                gone = [self.sessions.pop(k) for k in idle if not self.sessions[k].state.get("running")]
            for s in gone:
                s.close(10)

    def wanted(self) -> set:
        """The example keys some student looks at now (checks.py)."""
        with self.lock:
            sessions = list(self.sessions.values())
        return {s.state.get("example") for s in sessions}

    def close(self, timeout: float = 60.0):
        """Cancel every session's work and wait for it."""
        self.closing.set()
        self.checks.close()
        for s in list(self.sessions.values()):
            s.stop.set()
        for s in list(self.sessions.values()):
            s.close(timeout)
        self.jobs.close()
