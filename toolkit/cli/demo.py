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


def _command(a, task, rel):
    """(the perceived objects or None, the command, names by segment): the words of --command
    parsed, or the goal as one step, objects named by the simulator."""
    from ..language import name_segments, one_step, parse, world_colours
    from ..models.classifier import load_classifier

    if a.command is None:
        task.goal = goal_of(a.goal) or task.goal
        return None, one_step(task.query, task.anchor, task.goal), dict(enumerate(task.names, start=1))
    _, clf = load_classifier(a.checkpoints)
    seen = name_segments(task.obs.points, task.obs.labels, world_colours(task.world), rel, clf)
    return seen, parse(a.command, seen), {p.segment: p.name for p in seen}


def main(a):
    import torch

    from ..models import load_models
    from ..world.tasks import make_task
    from ..world.user_object import with_query

    torch.set_num_threads(2)
    t0 = time.time()
    user = user_object(a)
    writable_dir(a.out)
    say = (lambda s: print(s, file=sys.stderr)) if a.json else print
    goal_of(a.goal)
    if a.command is not None and a.goal is not None:
        raise ValueError("give either --command or --goal, not both")
    rel, disc = load_models(a.checkpoints)
    task = make_task(a.seed, reachable=a.goal is None, object_set=a.objects)
    task = task if user is None else with_query(task, user)
    seen, command, names = _command(a, task, rel)
    if seen is not None:
        say("the robot sees: " + ", ".join(p.name for p in seen))
    say("task:\n" + command.describe(names))
    out, page = _carried_out(a, task, command, names, (rel, disc), say)
    _report(a, command, names, out, page, t0)


def _carried_out(a, task, command, names, models, say) -> tuple:
    """The command's steps carried out by the Panda (robot.arrangement), each plan, execution and
    outcome drawn as it comes; returns (the SequenceOutcome, the page's path)."""
    from ..language import steps_of
    from ..language.outcome import outcome_words
    from ..planning import preset
    from ..robot import IK
    from ..robot.arrangement import run_sequence
    from ..viewer import Viewer, save, save_png, show_execution, show_plan, show_sensed
    from ..viewer.drawing import moves_of, show_end_state
    from ..world.predicates import outcome_text
    from ..world.sensing import Sensor

    n = len(command.steps)
    with Viewer(live=not a.headless, port=a.port, step=a.step, title=f"demo: {a.command or command.text}") as v:
        v.look_at()
        v.world(task.world)
        first = command.steps[0]
        v.task(names, first.query, first.terms[0][1], first.terms[0][0])

        def drawn_plan(k, problem, plan, tries):  # each plan, before the arm tries it
            if tries == 0:
                if n > 1:
                    v.step(f"step {k + 1} of {n}: {command.steps[k].describe(names)}")
                show_sensed(v, problem, name=f"pipeline/cloud{k + 1}")
            else:
                say(f"plan {tries} gave the arm nothing to execute: planning again with fresh draws")
            show_plan(
                v, problem, plan, name=f"pipeline/plan{k + 1}" + (f"_{tries + 1}" if tries else ""), world=task.world
            )

        def drawn_step(k, s):  # each step, once the arm is done
            if s.execution is not None:
                show_execution(v, task.world, s.execution)
            settled = "" if s.execution is None else "; " + outcome_text(s.execution.goal_holds, s.execution.moved)
            v.step(f"step {k + 1}: planned {s.planned}, grasped {s.grasped}, placed {s.placed} ({s.reason}){settled}")

        full = preset("full_lf100", *models)
        out = run_sequence(
            task.world, steps_of(command), full, IK(), a.seed, task.obs, on_plan=drawn_plan, on_step=drawn_step
        )
        show_end_state(v, task.world, moves_of(out), outcome_words(out, names))  # where it settled, beside the plan
        with Sensor(task.world) as camera:  # the start page's picture: the kitchen as the arm left it
            save_png(os.path.join(a.out, "thumbnail.png"), camera.observe(rgb=True).rgb)
        return out, save(v.recording(), os.path.join(a.out, "demo.html"), doc=__doc__)


def _report(a, command, names, out, page, t0) -> None:
    """The outcome: for a goal {planned, grasped, placed, plans}; for a command each step's and
    whether every goal holds at the end."""
    steps = [{"planned": s.planned, "grasped": s.grasped, "placed": s.placed, "reason": s.reason} for s in out.steps]
    if a.command is None:
        s = out.steps[0]
        result = {"planned": s.planned, "grasped": s.grasped, "placed": s.placed, "plans": s.plans}
    else:
        result = {"command": a.command, "parse": [s.describe(names) for s in command.steps], "steps": steps}
        result.update(holds_at_end=out.holds_at_end, success=out.success)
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
