"""A class in one server: the models loaded once, a session per student, and a queue for the cores.

    room = Room(checkpoints, seed)        # the models, loaded once
    s = room.session(student)             # this browser's own scene, plan and execution
    with room.queue.turn(s): ...          # at most `slots` actions run at once; the rest wait in order

A student is the random id the page's cookie carries (server.py).  Each session makes its own
scene and keeps its own pages, so a student's page never changes because of another's click.
The models are shared (read only); the IK solver, which keeps a state, is each session's own.
"""

import contextlib
import os
import re
import threading

import torch

from ..models import load_models
from ..models.classifier import load_classifier

MAX_STUDENTS = 60  # our choice: sessions one server keeps (each holds a MuJoCo scene, ~30 MB)
STUDENT_ID = re.compile(r"[A-Za-z0-9_-]{8,64}")  # what a student id may look like (new_token's alphabet)


class Models:
    """The relation predictor, the discriminators (loaded when first asked for) and the classifier."""

    def __init__(self, checkpoints: str | None = None):
        torch.set_num_threads(2)
        self.checkpoints = checkpoints
        self.rel, disc = load_models(checkpoints)
        self.discs = {"discriminator.pt": disc}
        _, self.clf = load_classifier(checkpoints)
        self.lock = threading.Lock()

    def disc(self, name: str):
        with self.lock:
            if name not in self.discs:
                self.discs[name] = load_models(self.checkpoints, name)[1]
            return self.discs[name]


class Queue:
    """Actions in the order asked for, at most `slots` at once.  Background work (checking a scene's
    example) waits while any student's action waits, and holds at most slots - 1 (at least 1) slots,
    so a student's click never waits behind more than the actions before it."""

    def __init__(self, slots: int):
        self.slots, self.running, self.waiting = slots, 0, []
        self.later, self.running_later = [], 0  # background work: waiting, and running
        self.most_waiting = 0  # the longest the students' line has been
        self.changed = threading.Condition()

    def place(self, who) -> int | None:
        """1 for the next to run, 2 after it, ...; None when `who` is not waiting."""
        with self.changed:
            return self.waiting.index(who) + 1 if who in self.waiting else None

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
    def __init__(self, checkpoints: str | None = None, seed: int = 0, slots: int | None = None, user=None):
        self.models, self.user = Models(checkpoints), user  # user: every scene's query (classroom --object)
        self.queue = Queue(slots or os.cpu_count() or 1)
        self.seed, self.sessions, self.lock = seed, {}, threading.Lock()

    def session(self, student: str):
        """The student's session, made (with its first scene, in its own worker) on their first call."""
        from .session import Session

        if not STUDENT_ID.fullmatch(student or ""):
            raise ValueError("open the classroom's page first: it gives each browser its own session")
        with self.lock:
            if student not in self.sessions:
                if len(self.sessions) >= MAX_STUDENTS:
                    raise RuntimeError(f"the classroom is full: {MAX_STUDENTS} sessions; ask the instructor")
                self.sessions[student] = Session(self.models, self.queue, self.seed, self.user)
            return self.sessions[student]

    def close(self, timeout: float = 60.0):
        """Cancel every session's work and wait for it."""
        for s in list(self.sessions.values()):
            s.stop.set()
        for s in list(self.sessions.values()):
            s.close(timeout)
