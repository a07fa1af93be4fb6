"""One student's scene, planner and robot: what the buttons of the classroom's page do.

    s = Session(models, queue, seed)  # room.Models (shared), room.Queue; the first scene is made
    s.new_scene(seed, setting, objects)   # a kitchen, sensed; its objects named by what the camera saw,
                                      # and an example command checked on a copy of it (example.py)
    s.start_plan(command, preset, discriminator)   # parse now; plan in a worker thread
    s.start_execute()                 # the Panda carries the planned steps out, in a worker thread
    s.live_view()                     # while it runs: the newest frame's poses (live.py)
    s.cancel()                        # the running plan or execution stops at its next iteration or step
    s.close()                         # cancel and wait for the worker and the check (the server's last act)

Each result is a page like the lessons' (viewer.page: legend, steps, Previous/Next, Play),
kept in memory by number; `status()` says which page is newest, what runs (or its place in the
queue), the parse, the messages and the outcome.  Every action runs in the session's worker
thread once the queue gives it a turn; one action of a session at a time: another asked for
meanwhile is refused, and a refused action leaves the session as it was.
"""

import threading
import time

import mujoco
import numpy as np

from .. import config as C
from ..language import CommandError, name_segments, parse, plan_steps, problem_for, steps_of, world_colours
from ..planning import preset as make_preset
from ..planning.parts import EXTRA_PRESETS, PRESETS
from ..robot import IK
from ..robot.arrangement import run_sequence
from ..viewer import Viewer, render, show_execution, show_plan
from ..viewer.drawing import above_floor, show_iterations
from ..world.predicates import outcome_text
from ..world.sensing import Sensor
from .example import check_example, scene_task
from .live import live_pose

SETTINGS = {"counter": {"drawer_open": False}, "drawer": {"drawer_open": True}, "large box": {"big_box": True}}
DISCRIMINATORS = ("discriminator.pt", "discriminator_edge.pt")
HIGHLIGHT_SIZE = 0.012  # our choice: the pointed-at object's points, drawn this large


class Busy(RuntimeError):
    """Another action is running."""


class Cancelled(Exception):
    """The running action was cancelled (raised between its iterations or steps)."""


class Session:
    def __init__(self, models, queue, seed: int = 0, user=None):
        self.models, self.queue, self.ik = models, queue, None  # the IK solver is made with the first scene
        self.user = user  # the instructor's own object (an ObjectSpec, `classroom --object`) as every query, or None
        self.live, self.scratch = {"n": 0, "qpos": None}, None  # the running execution's newest frame
        self.lock = threading.Lock()
        self.running = None  # what runs now ("planning", "executing"), or None
        self.stop, self.worker = threading.Event(), None  # Cancel's flag; the thread that works
        self.pages, self.page_id, self.view = {}, 0, None  # view: what the newest page shows
        self.state = {"message": "", "parse": [], "outcome": None, "timing": {}}
        self.task = self.obs = self.command = None
        self.seen = []
        self.seed, self.setting, self.objects = seed, "counter", C.SHOWN_OBJECT_SET
        self.example, self.scene_no = None, 0  # the proposed command
        self.checker, self.closing = None, threading.Event()  # the thread that checks it, and its stop
        self.new_scene(seed, "counter", C.SHOWN_OBJECT_SET)

    # ------------------------------------------------------------ the buttons
    def new_scene(self, seed: int, setting: str = "counter", objects: str = C.SHOWN_OBJECT_SET) -> dict:
        """Make, sense and name a kitchen in the worker; the old scene stays until the new one is made."""
        if setting not in SETTINGS:
            raise ValueError(f"unknown kitchen setting {setting!r}; choose from {', '.join(SETTINGS)}")
        C.check_object_set(objects)
        self._work("making a scene", lambda: self._make_scene(int(seed), setting, objects))
        return self.status()

    def start_plan(self, command: str, preset: str = "full_lf100", discriminator: str = DISCRIMINATORS[0]) -> dict:
        """Parse at once (a bad command is a message, nothing runs); plan in a worker thread."""
        text, preset_name = command, preset
        if preset_name not in PRESETS + EXTRA_PRESETS:
            raise ValueError(f"unknown preset {preset_name!r}; choose from {', '.join(PRESETS + EXTRA_PRESETS)}")
        if discriminator not in DISCRIMINATORS:
            raise ValueError(f"unknown discriminator {discriminator!r}; choose from {', '.join(DISCRIMINATORS)}")
        self._refuse_if_busy()
        try:
            command = parse(text, self.seen)
        except CommandError as e:
            self.state.update(message=str(e), parse=[], outcome=None)
            return self.status()
        names = self.names
        self.state.update(parse=[s.describe(names) for s in command.steps], outcome=None, timing={})
        parts = make_preset(preset_name, self.models.rel, self.models.disc(discriminator))
        self._work("planning", lambda: self._plan(command, parts, preset_name))
        return self.status()

    def parse_only(self, command: str) -> dict:
        """The parse of a command as typed, or the message that says what is wrong (nothing runs)."""
        try:
            command = parse(command, self.seen)
        except CommandError as e:
            return {"parse": [], "problem": str(e)}
        return {"parse": [s.describe(self.names) for s in command.steps], "problem": None}

    def start_execute(self) -> dict:
        if self.command is None:
            raise ValueError("plan a command first: Execute carries out the last plan")
        self._refuse_if_busy()
        self._work("executing", self._execute)
        return self.status()

    def cancel(self) -> dict:
        """Stop the running plan or execution at its next CEM iteration or step."""
        if self.running not in ("planning", "executing"):
            raise ValueError("nothing to cancel: no plan or execution is running")
        self.stop.set()
        self.state["message"] = f"cancelling {self.running} ..."
        return self.status()

    def close(self, timeout: float = 60.0):
        """Cancel what runs and wait (up to `timeout` s) for the worker thread to end."""
        self.stop.set()
        self.closing.set()
        for thread in (self.worker, self.checker):
            if thread is not None:
                thread.join(timeout)

    def status(self) -> dict:
        return {
            "running": self.running,
            "queue_place": self.queue.place(self),
            "view": self.view,
            "example": self.example,
            "page": self.page_id,
            "seed": self.seed,
            "setting": self.setting,
            "object_set": self.objects,
            "objects": [{"segment": p.segment, "name": p.name} for p in self.seen or []],
            **self.state,
        }

    # ------------------------------------------------------------ the work
    @property
    def names(self) -> dict:
        return {p.segment: p.name for p in self.seen}

    def _listing(self):
        return "the robot sees " + ", ".join(p.name for p in self.seen)

    def _sense(self):
        """The scene as the arm left it, sensed again: the next command plans on it."""
        with Sensor(self.task.world) as sensor:
            self.obs = sensor.observe(noise=True, rng=np.random.default_rng([self.seed, 9, self.page_id]))
        self._name()
        self.command = None

    def _make_scene(self, seed, setting, objects):
        task = scene_task(seed, {**SETTINGS[setting], "object_set": objects}, self.user)
        colours = world_colours(task.world)
        seen = name_segments(task.obs.points, task.obs.labels, colours, self.models.rel, self.models.clf)
        self.seed, self.setting, self.task, self.obs, self.seen = seed, setting, task, task.obs, seen
        self.objects = objects
        self.command, self.plans = None, None
        self.ik = self.ik or IK()  # made once, with the first scene, so that Execute does not wait for it
        self.state.update(message=f"scene {self.seed} ({setting}): " + self._listing(), parse=[], outcome=None)
        self._page("scene", lambda v: None)
        self._check_example()

    def _check_example(self):
        """In a thread of its own (a turn of the queue): an example command checked on a copy of the
        new scene (example.py); shown when ready, unless another scene was made meanwhile."""
        self.scene_no += 1
        mine, seed, seen = self.scene_no, self.seed, list(self.seen)
        setting = {**SETTINGS[self.setting], "object_set": self.objects}
        self.closing.set()  # the check of the scene before, if it still runs, stops
        stop = self.closing = threading.Event()
        self.example = {"checking": True}

        def run():
            try:
                with self.queue.turn(object(), stop, background=True):
                    found = check_example(seed, setting, seen, self.models, stop, self.user)
                answer = {"command": found.command, "checked": found.checked, "why": found.why}
            except InterruptedError:
                return
            except Exception as e:  # the page says so; the session goes on
                answer = {"command": "", "checked": False, "why": f"no example: {type(e).__name__}: {e}"}
            if self.scene_no == mine:
                self.example = answer

        self.checker = threading.Thread(target=run, daemon=True)
        self.checker.start()

    def _name(self):
        colours = world_colours(self.task.world)
        self.seen = name_segments(self.obs.points, self.obs.labels, colours, self.models.rel, self.models.clf)

    def _plan(self, command, parts, preset_name):
        t0 = self.asked  # the times a student waits: from the click, the queue included
        names, first = self.names, command.steps[0]

        def early(step, k, it):  # a Cancel takes effect here; the first iteration drawn as it ends
            if self.stop.is_set():
                raise Cancelled
            if step == 0 and "first_iteration_s" not in self.state["timing"]:
                problem = problem_for(self.obs.points, self.obs.labels, self.obs.camera, first)
                self._page("plan", lambda v: show_iterations(v, problem, [it], "plan/step1"))
                self.state["timing"]["first_iteration_s"] = round(time.perf_counter() - t0, 3)

        plans = plan_steps(self.obs.points, self.obs.labels, self.obs.camera, command, parts, self.seed, early)

        def draw(v):
            for k, (problem, result) in enumerate(plans, start=1):
                v.step(f"step {k} of {len(command.steps)}: {command.steps[k - 1].describe(names)}")
                show_plan(v, problem, result, name=f"plan/step{k}", world=self.task.world)

        self._page("plan", draw)
        self.state["timing"]["final_s"] = round(time.perf_counter() - t0, 3)
        found = len(plans) == len(command.steps) and all(r.found for _, r in plans)
        self.command, self.plans, self.parts = (command if found else None), plans, parts
        why = "" if found else f"; no pose found for step {len(plans)}: {plans[-1][1].reason}"
        self.state["message"] = f"planned with {preset_name}: {'every step found' if found else 'not found'}{why}"

    def _frame(self, k, q, phase):  # the newest frame of the running execution (live.py)
        self.live = {"n": self.live["n"] + 1, "step": k + 1, "phase": phase, "qpos": q}

    def live_view(self) -> dict:
        """The running execution's newest frame: its number, step, phase and the moving geoms' poses."""
        live = self.live
        if self.running != "executing" or live["qpos"] is None:
            return {"n": live["n"], "running": self.running}
        if self.scratch is None or self.scratch[0] is not self.task:
            self.scratch = (self.task, mujoco.MjData(self.task.world.model))
        pose = live_pose(self.task.world, live["qpos"], self.scratch[1])
        return {"n": live["n"], "running": self.running, "step": live["step"], "phase": live["phase"], "pose": pose}

    def _execute(self):
        names, command, t0 = self.names, self.command, time.perf_counter()
        self.live = {"n": 0, "step": 0, "phase": "", "qpos": None}

        def between(*_):  # a Cancel takes effect before the arm tries a plan and after each step
            if self.stop.is_set():
                raise Cancelled

        try:
            out = run_sequence(
                self.task.world,
                steps_of(command),
                self.parts,
                self.ik,
                self.seed,
                self.obs,
                on_plan=between,
                on_step=between,
                on_frame=self._frame,
            )
        except Cancelled:
            self._sense()
            raise

        def draw(v):
            for k, s in enumerate(out.steps, start=1):
                v.step(f"step {k}: {command.steps[k - 1].describe(names)}")
                if s.execution is not None:
                    show_execution(v, self.task.world, s.execution)

        self.state["outcome"] = {
            "steps": [step_outcome(s) for s in out.steps],
            "every_goal_holds_at_end": out.success,
        }
        self.state["timing"]["execute_s"] = round(time.perf_counter() - t0, 3)  # moved, settled and judged
        done = "done: every goal holds" if out.success else "done: not every goal holds"
        self.state["message"] = done + "; drawing the replay ..."
        self._page("execute", draw)
        self._sense()
        self.state["timing"]["replay_s"] = round(time.perf_counter() - t0, 3)  # ... and the replay page made
        self.state["message"] = done + "; " + self._listing()

    # ------------------------------------------------------------ pages and threads
    def _page(self, what, draw):
        """A new page: the world, the cloud, a hidden highlight layer per named object, then `draw`."""
        v = Viewer(live=False, title=f"classroom: {what}")
        v.look_at()
        v.world(self.task.world, names=self.names)
        keep = above_floor(self.obs.points)
        v.cloud("cloud/scene", self.obs.points[keep], self.obs.labels[keep], 0.005, keep=True)
        for p in self.seen:
            pts = self.obs.points[self.obs.labels == p.segment]
            v.points(f"highlight/{p.segment}", pts, np.tile((1.0, 1.0, 0.2), (len(pts), 1)), HIGHLIGHT_SIZE, keep=True)
        draw(v)
        if not v.steps:
            v.step(f"scene {self.seed}: {self._listing()}")
        self.pages[self.page_id + 1] = render(v.recording(), doc=f"Classroom: {what}\n\n{self.state['message']}")
        self.pages.pop(self.page_id - 4, None)  # keep the last few
        self.page_id, self.view = self.page_id + 1, what

    def _refuse_if_busy(self):
        if self.running:
            raise Busy(f"busy: {self.running} is running; wait until it ends")

    def _work(self, what, fn):
        """Run fn in the session's worker thread once the queue gives this session a turn."""
        with self.lock:
            self._refuse_if_busy()
            self.running, self.asked = what, time.perf_counter()
            self.stop.clear()
            self.state.update(message=f"{what} ...", timing={})

        def in_worker():
            try:
                with self.queue.turn(self, self.stop):
                    self.state["timing"]["waited_s"] = round(time.perf_counter() - self.asked, 3)
                    fn()
            except (Cancelled, InterruptedError):
                self.state["message"] = f"{what} cancelled"
            except Exception as e:  # the page shows what went wrong; the server goes on
                self.state["message"] = f"{what} failed: {type(e).__name__}: {e}"
            finally:
                self.running = None

        self.worker = threading.Thread(target=in_worker, daemon=True)
        self.worker.start()


def step_outcome(s) -> dict:
    """One executed step as the page shows it: what happened, and how it settled in words."""
    ex = s.execution
    return {
        "placed": s.placed,
        "planned": s.planned,
        "grasped": s.grasped,
        "reason": s.reason,
        "goal_holds": bool(ex.goal_holds) if ex else False,
        "moved_cm": None if ex is None or np.isnan(ex.moved) else round(100 * float(ex.moved), 1),
        "settled": "not placed" if ex is None else outcome_text(bool(ex.goal_holds), float(ex.moved)),
    }
