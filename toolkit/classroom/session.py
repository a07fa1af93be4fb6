"""One student's scene, plan and robot: what the buttons of the classroom's page do.

    s = Session(room, "student 3", seed)     # the first scene is made in the session's thread
    s.new_scene(seed, setting, objects)      # a kitchen, sensed, its objects named (jobs.scene_job)
    s.start_plan(command, preset, discriminator)   # parsed now; planned as a job (jobs.plan_job)
    s.start_execute()                        # the Panda carries the last plan out (jobs.execute_job)
    s.cancel()                               # the running job stops at its next iteration or frame
    s.demo(seed, setting, objects, command)  # the instructor's: this scene, this command typed and planned
    s.status(), s.live_view()                # what the page shows; the arm's newest frame
    s.close()                                # cancel and wait for the session's thread

What the session holds is a SessionState (state.py), read and written under its lock.  Each
action runs in the session's own thread once the room's queue gives it a turn, and sends its work
to the room's JobService (here, or a Dask worker); the job's answer is written into the state.
One action at a time: another asked for meanwhile is refused, and a refusal leaves the session as
it was.  A scene an Execute changed is sensed again, and each object keeps the name it had.
"""

import threading
import time

from .. import config as C
from ..language import CommandError, parse
from ..planning.settings import DEFAULT_PRESET, check_preset
from . import jobs
from .live import Cancelled
from .state import SessionState
from .worlds import SETTINGS, Scene

DISCRIMINATORS = ("discriminator.pt", "discriminator_edge.pt")


class Busy(RuntimeError):
    """Another action is running."""


def _choose(kind: str, value: str, choices) -> str:
    if value not in choices:
        raise ValueError(f"unknown {kind} {value!r}; choose from {', '.join(choices)}")
    return value


class Session:
    def __init__(self, room, label: str, seed: int):
        self.room = room
        self.state = SessionState(label, Scene(seed, "counter", room.objects, room.user))
        self.stop, self.worker = threading.Event(), None
        self.new_scene(seed, "counter", room.objects)

    # ------------------------------------------------------------ the buttons
    def new_scene(self, seed: int, setting: str = "counter", objects: str | None = None) -> dict:
        """Make, sense and name a kitchen; the old scene stays until the new one is made."""
        objects = objects or self.room.objects
        C.check_object_set(objects)
        scene = Scene(int(seed), _choose("kitchen setting", setting, SETTINGS), objects, self.room.user)
        self._work("making a scene", lambda: self._make_scene(scene))
        return self.status()

    def start_plan(self, command: str, preset: str = DEFAULT_PRESET, discriminator: str = DISCRIMINATORS[0]) -> dict:
        """Parse at once (a bad command is a message, nothing runs); plan as a job."""
        check_preset(preset)
        _choose("discriminator", discriminator, DISCRIMINATORS)
        self._refuse_if_busy()
        parsed = self.parse_only(command)
        if parsed["problem"]:
            self.state.set(message=parsed["problem"], parse=[], outcome=None)
            return self.status()
        self.state.set(parse=parsed["parse"], outcome=None, last_command=command)
        self._work("planning", lambda: self._plan(command, preset, discriminator))
        return self.status()

    def parse_only(self, command: str) -> dict:
        """The parse of a command as typed, a sentence a step, or what is wrong with it (nothing runs)."""
        seen = self.state.get("seen")
        try:
            parsed = parse(command, seen)
        except CommandError as e:
            return {"parse": [], "problem": str(e)}
        return {"parse": parsed.sentences({p.segment: p.name for p in seen}), "problem": None}

    def start_execute(self) -> dict:
        if self.state.get("planned") is None:
            raise ValueError("plan a command first: Execute carries out the last plan that found every step")
        self._work("executing", self._execute)
        return self.status()

    def cancel(self) -> dict:
        """Stop the running plan or execution at its next CEM iteration or simulated frame."""
        running = self.state.get("running")
        if running not in ("planning", "executing"):
            raise ValueError("nothing to cancel: no plan or execution is running")
        self.stop.set()
        self.state.set(message=f"cancelling {running} ...")
        return self.status()

    def demo(self, scene: Scene, command: str) -> None:
        """The instructor's demo, in a thread of its own: what runs is cancelled, then this scene is
        made and the command typed into the student's box and planned."""
        threading.Thread(target=self._demo, args=(scene, command), daemon=True).start()

    def _demo(self, scene: Scene, command: str) -> None:
        self.stop.set()
        if self.worker is not None:
            self.worker.join(60)

        def both():
            self._make_scene(scene)
            self.state.set(typed=command, parse=self.parse_only(command)["parse"], last_command=command)
            self.state.set(running="planning")
            self._plan(command, DEFAULT_PRESET, DISCRIMINATORS[0])

        self._work("making a scene", both)

    def close(self, timeout: float = 60.0):
        self.stop.set()
        if self.worker is not None:
            self.worker.join(timeout)

    def status(self) -> dict:
        out = self.state.status()
        out["queue_place"] = self.room.queue.place(self)
        out["example"] = self.room.checks.answer(self.state.get("example"))
        return out

    def live_view(self) -> dict:
        """The running execution's newest frame: its number, step, phase and the moving geoms' poses."""
        running, live = self.state.get("running", "live")
        return {"running": running, **live} if running == "executing" else {"n": live.get("n", 0), "running": running}

    def page(self, n: int) -> str | None:
        return self.state.page(n)

    # ------------------------------------------------------------ the work, as jobs
    def _arg(self, **more) -> dict:
        st = self.state
        scene, physics, obs, seen, remembered = st.get("scene", "physics", "obs", "seen", "remembered")
        base = {"scene": scene, "physics": physics, "obs": obs, "seen": seen, "remembered": remembered}
        return {**base, "seed": scene.seed, "checkpoints": self.room.checkpoints, **more}

    def _make_scene(self, scene: Scene):
        r = self.room.jobs.run(jobs.scene_job, {"scene": scene, "checkpoints": self.room.checkpoints})
        self.state.set(scene=scene, physics=r["physics"], obs=r["obs"], seen=r["seen"], remembered=[])
        self.state.set(
            planned=None, outcome=None, parse=[], typed="", message=r["message"], plan_found=None, executed=""
        )
        self.state.add_page(r["page"], "scene")
        self._ask_example((scene.key, "fresh"))

    def _ask_example(self, key):
        self.state.set(example=key)
        self.room.checks.ask(key, self._arg())

    def _on_message(self, message):
        kind, *rest = message
        if kind == "page":
            self.state.add_page(rest[1], rest[0])
            self.state.time("first_iteration_s", first=True)
        elif kind == "live":
            self.state.frame(rest[0])
        elif kind == "progress":
            self.state.set(progress=rest[0])
        elif kind == "outcome":
            self.state.set(outcome=rest[0], message="done: " + rest[0]["words"][-1] + " (drawing where it ended ...)")
            self.state.time("execute_s")

    def _plan(self, command: str, preset: str, discriminator: str):
        arg = self._arg(command=command, preset=preset, discriminator=discriminator)
        r = self.room.jobs.run(jobs.plan_job, arg, self._on_message, self.stop)
        if r.get("stopped"):
            raise Cancelled(r["stopped"])
        self.state.add_page(r["page"], "plan")
        self.state.time("final_s")
        planned = {"command": command, "preset": preset, "discriminator": discriminator}
        planned.update(camera=r["camera"], first=r["first"])
        self.state.set(planned=planned if r["found"] else None, plan_found=r["found"], message=r["message"])

    def _execute(self):
        planned, page_no = self.state.get("planned", "page_id")
        arg = self._arg(**{k: planned[k] for k in ("command", "preset", "discriminator", "first")}, page_no=page_no)
        self.state.set(live={"n": 0}, progress="step 1: sensing and planning")
        r = self.room.jobs.run(jobs.execute_job, arg, self._on_message, self.stop)
        self.state.time("end_state_s")
        new = {k: r[k] for k in ("physics", "obs", "seen", "remembered")}
        self.state.set(**new, planned=None)
        if r["stopped"]:
            where = r["stopped"]
            message = f"Execute cancelled: {where}; the scene stays as the simulation left it"
            self.state.set(outcome=None, executed=where, message=message)
        else:
            words = r["outcome"]["words"]
            self.state.set(outcome=r["outcome"], executed=words[-1], message="done: " + words[-1])
        page = self.state.add_page(r["page"], "execute")
        self._ask_example((self.state.get("scene").key, id(self), page))

    # ------------------------------------------------------------ the session's thread
    def _refuse_if_busy(self):
        running = self.state.get("running")
        if running:
            raise Busy(f"busy: {running} is running; wait until it ends")

    def _work(self, what: str, fn):
        """Run fn in the session's thread once the room's queue gives this session a turn."""
        with self.state.lock:
            if self.state.running:
                raise Busy(f"busy: {self.state.running} is running; wait until it ends")
            self.state.running, self.state.asked = what, time.perf_counter()
            self.state.message, self.state.timing, self.state.progress = f"{what} ...", {}, ""
            self.stop.clear()

        def in_thread():
            try:
                with self.room.queue.turn(self, self.stop):
                    self.state.time("waited_s")
                    fn()
            except (Cancelled, InterruptedError) as e:
                self.state.set(message=f"{self.state.get('running')} cancelled: {e}")
            except Exception as e:  # the page shows what went wrong; the server goes on
                self.state.set(message=f"{self.state.get('running')} failed: {e}")
            finally:
                self.state.set(running=None)

        self.worker = threading.Thread(target=in_thread, daemon=True)
        self.worker.start()
