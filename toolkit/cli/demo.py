"""`demo`: the whole pipeline on a kitchen task, shown step by step.

Sense the scene (segmented RGB-D cloud), pick a query, an anchor and a goal, plan the placement
(Algorithm 1; again with fresh draws where the arm can reach none of it), grasp, move and place
with the Panda in MuJoCo, and measure the outcome by physics.  The page (always) goes into --out;
--step waits between steps in the live viewer; --json prints {"planned", "grasped", "placed",
"plans"} alone on stdout.  With --command, the objects are named by what the camera sees and the
command's steps are carried out one after another.
"""

import json
import os
import sys
import time

from ..options import port, writable_dir
from . import COMMANDS


def add_commands(sub):
    d = sub.add_parser("demo", help=COMMANDS["demo"][1])
    d.add_argument("--out", default="out/demo", help="where demo.html goes")
    d.add_argument("--headless", action="store_true", help="no meshcat server, no waiting: only the page")
    d.add_argument("--step", action="store_true", help="live viewer: wait for Enter between steps")
    d.add_argument("--seed", type=int, default=0, help="task seed (and plan seed)")
    d.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")
    d.add_argument("--json", action="store_true", help="print {planned, grasped, placed} as JSON alone on stdout")
    d.add_argument(
        "--goal", default=None, help="comma-separated goal predicates (default: a random reachable direction)"
    )
    d.add_argument(
        "--command",
        default=None,
        help='a command in words instead of --goal, e.g. "put the red mug left of the yellow box, then move the'
        ' can near it": its steps are carried out in turn, the scene sensed again before each',
    )
    d.add_argument("--checkpoints", default=None, help="the models' folder (default: the shipped checkpoints/)")
    d.set_defaults(fn=main)


def main(a):
    import torch

    from ..models import load_models
    from ..planning import preset
    from ..robot import IK, run_task
    from ..viewer import Viewer, save, show_execution, show_plan, show_sensed
    from ..world import predicates as P
    from ..world.tasks import make_task

    torch.set_num_threads(2)
    t0 = time.time()
    writable_dir(a.out)
    say = (lambda s: print(s, file=sys.stderr)) if a.json else print
    goal = tuple(g.strip() for g in a.goal.split(",") if g.strip()) if a.goal is not None else None
    for g in goal or ():
        if g not in P.INDEX:
            raise ValueError(f"unknown predicate {g!r}; choose from {', '.join(P.PREDICATES)}")
    if goal == ():
        raise ValueError(f"the goal is empty; give one or more of {', '.join(P.PREDICATES)}")
    if a.command is not None and goal is not None:
        raise ValueError("give either --command or --goal, not both")
    rel, disc = load_models(a.checkpoints)
    if a.command is not None:
        return _main_command(a, say, rel, disc, t0)
    task = make_task(a.seed, reachable=goal is None)
    task.goal = goal or task.goal
    with Viewer(live=not a.headless, port=a.port, step=a.step, title="semantic placement demo") as v:
        v.look_at()
        v.world(task.world)
        v.task(dict(enumerate(task.names, start=1)), task.query, task.anchor, task.goal)
        q, an = task.names[task.query - 1], task.names[task.anchor - 1]
        say(f"task: put the {q} (segment {task.query}) {' and '.join(task.goal)} the {an} (segment {task.anchor})")

        def draw(problem, plan, k):  # each plan, before the arm tries it
            if k == 0:
                show_sensed(v, problem)
            else:
                say(f"plan {k} gave the arm nothing to execute: planning again with fresh draws")
            show_plan(v, problem, plan, name=f"pipeline/plan{'' if k == 0 else k + 1}", world=task.world)

        out = run_task(task, preset("full_lf100", rel, disc), IK(), seed=a.seed, on_plan=draw)
        if out.execution is not None:
            show_execution(v, task.world, out.execution)
        v.step(f"outcome: planned {out.planned}, grasped {out.grasped}, placed {out.placed}")
        v.world(task.world, "final", keep=False)
        page = save(v.recording(), os.path.join(a.out, "demo.html"), doc=__doc__)
    if a.json:
        print(json.dumps({"planned": out.planned, "grasped": out.grasped, "placed": out.placed, "plans": out.plans}))
    else:
        print(f"planned: {out.planned}, grasped: {out.grasped}, placed: {out.placed} ({out.reason})")
        print(f"plans made: {out.plans}")
        print(f"page: {page}")
        print(f"demo took {time.time() - t0:.1f} s")


def _main_command(a, say, rel, disc, t0):
    """demo --command: name what the camera sees, parse, and carry the steps out in turn."""
    from ..language import name_segments, parse, steps_of, world_colours
    from ..models.classifier import load_classifier
    from ..planning import preset
    from ..robot import IK
    from ..robot.arrangement import run_sequence
    from ..viewer import Viewer, save, show_execution, show_plan, show_sensed
    from ..world.tasks import make_task

    _, clf = load_classifier(a.checkpoints)
    task = make_task(a.seed)
    seen = name_segments(task.obs.points, task.obs.labels, world_colours(task.world), rel, clf)
    names = {p.segment: p.name for p in seen}
    say("the robot sees: " + ", ".join(p.name for p in seen))
    command = parse(a.command, seen)
    say("parse:\n" + command.describe(names))
    with Viewer(live=not a.headless, port=a.port, step=a.step, title=f"demo: {a.command}") as v:
        v.look_at()
        v.world(task.world)
        first = command.steps[0]
        v.task(names, first.query, first.terms[0][1], first.terms[0][0])
        out = run_sequence(task.world, steps_of(command), preset("full_lf100", rel, disc), IK(), a.seed, task.obs)
        for k, s in enumerate(out.steps, start=1):
            v.step(f"step {k} of {len(command.steps)}: {command.steps[k - 1].describe(names)}")
            show_sensed(v, s.problem, name=f"pipeline/cloud{k}")
            show_plan(v, s.problem, s.plan, name=f"pipeline/plan{k}", world=task.world)
            if s.execution is not None:
                show_execution(v, task.world, s.execution)
            v.step(f"step {k}: planned {s.planned}, grasped {s.grasped}, placed {s.placed} ({s.reason})")
        v.step(f"every goal holds at the end: {out.success}")
        v.world(task.world, "final", keep=False)
        page = save(v.recording(), os.path.join(a.out, "demo.html"), doc=__doc__)
    result = {
        "command": a.command,
        "parse": [s.describe(names) for s in command.steps],
        "steps": [
            {"planned": s.planned, "grasped": s.grasped, "placed": s.placed, "reason": s.reason} for s in out.steps
        ],
        "holds_at_end": out.holds_at_end,
        "success": out.success,
    }
    if a.json:
        print(json.dumps(result))
    else:
        for k, s in enumerate(result["steps"], start=1):
            print(f"step {k}: planned {s['planned']}, grasped {s['grasped']}, placed {s['placed']} ({s['reason']})")
        print(f"every goal holds at the end: {out.success}")
        print(f"page: {page}")
        print(f"demo took {time.time() - t0:.1f} s")
