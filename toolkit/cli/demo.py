"""`demo`: the whole pipeline on a kitchen task, shown step by step.

Sense the scene (segmented RGB-D cloud), pick a query, an anchor and a goal, plan the placement
(Algorithm 1), grasp, move and place with the Panda in MuJoCo, and measure the outcome by
physics.  The page (always) goes into --out; --step waits between steps in the live viewer;
--json prints {"planned", "grasped", "placed"} alone on stdout.
"""

import json
import os
import sys
import time

import torch

from ..models import load_models
from ..options import port, writable_dir
from ..planning import preset
from ..robot import IK, execute_plan, plan_for_arm
from ..viewer import Viewer, show_execution, show_plan, show_sensed
from ..world import predicates as P
from ..world.tasks import make_task


def add_commands(sub):
    d = sub.add_parser("demo", help="the main job: a kitchen task, sensed, planned, picked and placed, and shown")
    d.add_argument("--out", default="out/demo", help="where demo.html goes")
    d.add_argument("--headless", action="store_true", help="no meshcat server, no waiting: only the page")
    d.add_argument("--step", action="store_true", help="live viewer: wait for Enter between steps")
    d.add_argument("--seed", type=int, default=0, help="task seed (and plan seed)")
    d.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")
    d.add_argument("--json", action="store_true", help="print {planned, grasped, placed} as JSON alone on stdout")
    d.add_argument(
        "--goal", default=None, help="comma-separated goal predicates (default: a random reachable direction)"
    )
    d.add_argument("--checkpoints", default=None, help="the models' folder (default: the shipped checkpoints/)")
    d.set_defaults(fn=main)


def main(a):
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
    rel, disc = load_models(a.checkpoints)
    task = make_task(a.seed, reachable=goal is None)
    task.goal = goal or task.goal
    with Viewer(live=not a.headless, port=a.port, step=a.step, title="semantic placement demo") as v:
        v.look_at()
        v.world(task.world)
        v.task(dict(enumerate(task.names, start=1)), task.query, task.anchor, task.goal)
        q, an = task.names[task.query - 1], task.names[task.anchor - 1]
        say(f"task: put the {q} (segment {task.query}) {' and '.join(task.goal)} the {an} (segment {task.anchor})")
        problem, plan = plan_for_arm(task, preset("full_lf100", rel, disc), seed=a.seed)
        show_sensed(v, problem)
        show_plan(v, problem, plan, name="pipeline/plan", world=task.world)
        out = execute_plan(task, problem, plan, IK(), plan.seconds)
        if out.execution is not None:
            show_execution(v, task.world, out.execution)
        v.step(f"outcome: planned {out.planned}, grasped {out.grasped}, placed {out.placed}")
        v.world(task.world, "final", keep=False)
        page = v.save_html(os.path.join(a.out, "demo.html"), doc=__doc__)
    if a.json:
        print(json.dumps({"planned": out.planned, "grasped": out.grasped, "placed": out.placed}))
    else:
        print(f"planned: {out.planned}, grasped: {out.grasped}, placed: {out.placed} ({out.reason})")
        print(f"page: {page}")
        print(f"demo took {time.time() - t0:.1f} s")
