"""An example command for a new scene, checked before it is proposed: a first try that works.

    found = check_example(seed, setting_kwargs, seen, models)
    found.command, found.checked, found.why

The candidates are commands a student would type about the objects the robot named ("put the
red mug left of the blue box"), in a fixed order.  Each is carried out exactly as Execute will
carry it out (robot.arrangement.run_sequence, the same seed and parts), on a copy of the scene
made again from its seed; the first whose every goal holds is proposed as checked.  When none
does within the budget, the last one tried is proposed and marked with why it fails.
"""

from dataclasses import dataclass

from ..language import CommandError, parse, steps_of
from ..planning import preset as make_preset
from ..robot import IK
from ..robot.arrangement import run_sequence
from ..world.tasks import make_task
from ..world.user_object import with_query

RELATIONS = ("left of", "right of", "in front of", "behind", "near")  # our choice: the order tried
MAX_RUNS = 3  # our choice: candidates carried out before giving up (each plans, most also execute)
PRESET = "full_lf100"  # the planner's default parts, as the page's menu starts with them


@dataclass
class Example:
    command: str
    checked: bool  # every goal held when it was carried out on a copy of the scene
    why: str  # what happened, in words


def candidates(seen: list):
    """Commands about the named objects: each ordered pair, each relation."""
    pairs = [(q, a) for q in seen for a in seen if a is not q]
    for r in range(len(RELATIONS)):  # every pair once before any pair twice, with varied relations
        for n, (q, a) in enumerate(pairs):
            yield f"put the {q.name} {RELATIONS[(n + r) % len(RELATIONS)]} the {a.name}"


def _halts(stop) -> dict:
    """run_sequence's callbacks that stop a check (InterruptedError) soon after `stop` is set."""

    def halt(*_):
        if stop is not None and stop.is_set():
            raise InterruptedError("the example's check was stopped")

    return {"on_plan": halt, "on_step": halt, "on_frame": halt}


def scene_task(seed: int, setting: dict, user=None):
    """Scene `seed` as the classroom makes it (`setting`: make_task's keywords: the drawer, the box,
    the object set), with the instructor's own object (an ObjectSpec) in the query's place if given."""
    task = make_task(seed, reachable=True, **setting)
    return task if user is None else with_query(task, user)


def check_example(seed: int, setting: dict, seen: list, models, stop=None, user=None) -> Example:
    """The first candidate whose every goal holds when run on a fresh copy of scene `seed`
    (scene_task's setting and user)."""
    parts, ik, last = make_preset(PRESET, models.rel, models.disc("discriminator.pt")), IK(), None
    runs = 0
    for text in candidates(seen):
        if runs >= MAX_RUNS or (stop is not None and stop.is_set()):
            break
        try:
            command = parse(text, seen)
        except CommandError:
            continue
        task = scene_task(seed, setting, user)
        out = run_sequence(task.world, steps_of(command), parts, ik, seed, task.obs, **_halts(stop))
        runs += 1
        step = out.steps[-1]
        if out.success:
            return Example(text, True, "checked: planned, executed, and every goal held")
        last = Example(text, False, f"will fail: {step.reason}")
    return last or Example("", False, "no command to propose: the robot names fewer than two objects")
