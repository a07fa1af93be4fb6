"""What one student's session holds, in one place, under one lock.

    st = SessionState("student 3", scene)
    st.set(message="planning ...")        # every write takes the lock
    st.add_page(html, "plan")             # a new view; the last KEEP_PAGES are kept
    st.status()                           # a copy of what the page shows, taken under the lock

The session's thread (the buttons' work) and the server's (the page asking) both go through
these methods; nothing else writes a field.
"""

import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .worlds import Scene

KEEP_PAGES = 4  # our choice: the views a session keeps (each a few MB: the kitchen's meshes and meshcat)


@dataclass
class SessionState:
    label: str  # how the instructor's page names the student ("student 3")
    scene: Scene
    physics: np.ndarray | None = None  # the scene's state now (worlds.physics_of)
    obs: object = None  # the view the robot plans on now (sensing.Observation, without its images)
    seen: list = field(default_factory=list)  # names.Perceived: the objects in view, by their lasting names
    remembered: list = field(default_factory=list)  # objects named before and out of view now
    running: str | None = None  # what runs now ("making a scene", "planning", "executing"), or None
    asked: float = 0.0  # when the running action was asked for (perf_counter)
    message: str = ""
    parse: list = field(default_factory=list)  # the last command's steps, each a sentence
    outcome: dict | None = None  # the last execution's: its words, and whether every goal holds
    timing: dict = field(default_factory=dict)  # the running or last action's times (s)
    last_timing: dict = field(default_factory=dict)  # each time's latest value, whichever action set it
    progress: str = ""  # the running execution's phase, in words
    planned: dict | None = None  # the last plan that found every step: what Execute carries out
    example: tuple | None = None  # the key of this scene's example on the room's board (checks.py)
    typed: str = ""  # a command put in the student's command box (the instructor's demo)
    last_command: str = ""
    plan_found: bool | None = None  # whether the last plan found every step (None: nothing planned yet)
    executed: str = ""  # the last Execute's outcome in a few words (the instructor's page)
    live: dict = field(default_factory=lambda: {"n": 0})  # the running execution's newest frame
    pages: dict = field(default_factory=dict)  # number -> page HTML
    page_id: int = 0
    view: str | None = None  # what the newest page shows
    active: float = field(default_factory=time.monotonic)  # the student's last request
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)

    def set(self, **fields) -> None:
        with self.lock:
            for k, v in fields.items():
                setattr(self, k, v)

    def get(self, *names):
        """The fields named, read under the lock (one value, or a tuple of them)."""
        with self.lock:
            out = tuple(getattr(self, n) for n in names)
        return out[0] if len(out) == 1 else out

    def time(self, key: str, since: float | None = None, first: bool = False) -> None:
        """timing[key] = seconds since `since` (default: the click); first: only if not yet set."""
        with self.lock:
            if not (first and key in self.timing):
                self.timing[key] = round(time.perf_counter() - (since or self.asked), 3)
                self.last_timing[key] = self.timing[key]

    def add_page(self, page: str, what: str) -> int:
        with self.lock:
            self.page_id += 1
            self.pages[self.page_id] = page
            self.pages.pop(self.page_id - KEEP_PAGES, None)
            self.view = what
            return self.page_id

    def page(self, n: int) -> str | None:
        with self.lock:
            return self.pages.get(n)

    def frame(self, frame: dict) -> None:
        """The running execution's newest frame (live.LiveFrames), numbered as it comes."""
        with self.lock:
            self.live = {"n": self.live.get("n", 0) + 1, **frame}
            self.progress = f"step {frame['step']}: {frame['phase']}"

    def status(self) -> dict:
        """What the page shows, copied under the lock."""
        with self.lock:
            return {
                "running": self.running,
                "view": self.view,
                "page": self.page_id,
                "seed": self.scene.seed,
                "setting": self.scene.setting,
                "object_set": self.scene.objects,
                "objects": [{"segment": p.segment, "name": p.name} for p in self.seen],
                "message": self.message,
                "parse": list(self.parse),
                "outcome": self.outcome,
                "timing": dict(self.timing),
                "progress": self.progress if self.running == "executing" else "",
                "typed": self.typed,
                "camera": (self.planned or {}).get("camera"),
                "planned": self.planned is not None,
            }
