"""`demo`: the whole pipeline on a kitchen task, shown step by step.

Sense the scene (segmented RGB-D cloud), take a goal (the task's own, --goal's predicates, or a
command in words whose objects are named by what the camera sees: a goal is a command of one
step), plan each step's placement (Algorithm 1; again with fresh draws where the arm can reach none
of it), grasp, move and place with the Panda in MuJoCo, and measure the outcome by physics, the
scene sensed again before each step.  The page (always) goes into --out; --step waits between
steps in the live viewer; --json prints the outcome alone on stdout.
"""

import json
import os
import sys
import time

from .. import config as C
from ..options import seed, writable_dir
from . import COMMANDS
from .carried import carried_out, step_json
from .shared import (
    add_goal_or_command,
    add_live_viewer,
    add_models,
    add_object_set,
    add_user_object,
    goal_of,
    user_object,
)


def add_commands(sub):
    d = sub.add_parser("demo", help=COMMANDS["demo"][1])
    d.add_argument("--out", default="out/demo", help="where demo.html goes")
    d.add_argument("--headless", action="store_true", help="no meshcat server, no waiting: only the page")
    add_live_viewer(d)
    d.add_argument("--seed", type=seed, default=0, help="task seed (and plan seed)")
    d.add_argument(
        "--json",
        action="store_true",
        help="print the outcome ({planned, grasped, placed}, ...) as JSON alone on stdout",
    )
    add_goal_or_command(
        d,
        "comma-separated goal predicates (default: a random reachable direction)",
        'a command in words instead of --goal, e.g. "put the red mug left of the yellow box, then move the'
        ' can near it": its steps are carried out in turn, the scene sensed again before each',
    )
    add_models(d)
    add_object_set(d, C.SHOWN_OBJECT_SET)
    add_user_object(d)
    d.set_defaults(fn=main)


def _command(a, task, rel, user=None):
    """(the perceived objects or None, the command, names by segment): the words of --command
    parsed, or the goal as one step, objects named by the simulator; a user's object by its file's name."""
    from ..language import name_segments, one_step, parse, with_own_name, world_colours
    from ..models.classifier import load_classifier

    if a.command is None:
        task.goal = goal_of(a.goal) or task.goal
        names = {k: n.replace("_", " ") for k, n in enumerate(task.names, start=1)}
        return None, one_step(task.query, task.anchor, task.goal), names
    _, clf = load_classifier(a.checkpoints)
    seen = name_segments(task.obs.points, task.obs.labels, world_colours(task.world), rel, clf)
    seen = seen if user is None else with_own_name(seen, task.query, user.name)
    return seen, parse(a.command, seen), {p.segment: p.name for p in seen}


def main(a):

    from ..models import load_models
    from ..world.tasks import make_task
    from ..world.user_object import for_command

    t0 = time.time()
    user = user_object(a)
    writable_dir(a.out)
    say = (lambda s: print(s, file=sys.stderr)) if a.json else print
    goal_of(a.goal)
    if a.command is not None and a.goal is not None:
        raise ValueError("give either --command or --goal, not both")
    rel, disc = load_models(a.checkpoints)
    task = make_task(a.seed, reachable=a.goal is None, object_set=a.objects)
    task = task if user is None else for_command(task, user)
    seen, command, names = _command(a, task, rel, user)
    if seen is not None:
        say("the robot sees: " + ", ".join(p.name for p in seen))
    say("task:\n" + command.describe(names))
    page = os.path.join(a.out, "demo.html")
    title = f"demo: {a.command or command.text}"
    out, page = carried_out(task, command, names, (rel, disc), page, title, say, not a.headless, a.port, a.step)
    _report(a, command, names, out, page, t0)


def _report(a, command, names, out, page, t0) -> None:
    """The outcome: for a goal its step's (planned, grasped, placed, moved_cm, ...); for a command
    each step's; and whether every goal holds at the end, the objects by name."""
    steps = [step_json(s, names) for s in out.steps]
    if a.command is None:
        result = {**steps[0], "every_goal_holds": out.success}
    else:
        result = {"command": a.command, "parse": command.sentences(names), "steps": steps}
        result.update(holds_at_end=out.holds_at_end, success=out.success, every_goal_holds=out.success)
    if a.json:
        print(json.dumps(result))
        return
    for k, s in enumerate(steps, start=1):
        print(f"step {k}: planned {s['planned']}, grasped {s['grasped']}, placed {s['placed']} ({s['reason']})")
    if a.command is None:
        print(f"plans made: {out.steps[0].plans}")
    print(f"every goal holds at the end: {out.success}")
    print(f"page: {page}")
    print(f"demo took {time.time() - t0:.1f} s")
