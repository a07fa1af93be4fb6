"""`plan`: plan a placement on a task (by seed) or on a saved scene, print the result and write the
viewer page with every iteration (samples coloured by cost, elites, the final placement)."""

import json
import os
import sys

import torch

from ..eval.judge import judge
from ..models import load_models
from ..options import port, segment_id, writable_dir, writable_file
from ..planning import Problem, find_placement, preset
from ..planning.parts import PRESET_HELP
from ..viewer import Viewer, show_plan
from ..viewer.drawing import above_floor
from ..world import scene_file
from ..world.tasks import make_task
from .evaluate import NO_HIDE_HELP


def add_commands(sub):
    p = sub.add_parser("plan", help="plan a placement on a task or a saved scene")
    p.add_argument("--seed", type=int, default=0, help="task seed (a kitchen with held-out objects) and plan seed")
    p.add_argument("--scene", default=None, help="a saved scene .npz (from --save) instead of --seed")
    p.add_argument("--query", type=segment_id, default=None, help="segment id of the object to move")
    p.add_argument("--anchor", type=segment_id, default=None, help="segment id of the reference object")
    p.add_argument("--goal", default=None, help="comma-separated predicates, e.g. right_of or left_of,near")
    p.add_argument("--preset", default="full_lf100", help=f"the planner's parts: {PRESET_HELP}")
    p.add_argument("--checkpoints", default=None, help="the models' folder (default: the shipped checkpoints/)")
    p.add_argument(
        "--discriminator",
        default=None,
        help="another discriminator file (path or name in --checkpoints), e.g. discriminator_edge.pt",
    )
    p.add_argument("--out", default="out/plan", help="where plan.html goes")
    p.add_argument("--save", default=None, help="save the sensed scene to this .npz")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--no-hide", action="store_true", help=NO_HIDE_HELP)
    p.add_argument(
        "--execute", action="store_true", help="also move the object there in MuJoCo and judge (--seed only)"
    )
    p.add_argument(
        "--step", action="store_true", help="show the plan live in meshcat on 127.0.0.1, Enter between steps"
    )
    p.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")
    p.set_defaults(fn=main)


def _problem(a):
    """The problem (and the task, for --seed) with --query, --anchor and --goal applied."""
    task = None
    if a.scene:
        s = scene_file.load(a.scene)
        problem = Problem(s.points, s.labels, s.query, s.anchor, s.goal, s.camera)
    else:
        task = make_task(a.seed)
        problem = Problem.of(task)
    if a.query is not None:
        problem.query = a.query
    if a.anchor is not None:
        problem.anchor = a.anchor
    if a.goal is not None:
        problem.goal = tuple(g.strip() for g in a.goal.split(",") if g.strip())
    if task is not None:
        task.query, task.anchor, task.goal = problem.query, problem.anchor, problem.goal
    return problem, task


def main(a):
    from ..planning.planner import check_problem

    torch.set_num_threads(2)
    writable_dir(a.out)
    if a.save:
        writable_file(a.save)
    rel, disc = load_models(a.checkpoints, a.discriminator)
    parts = preset(a.preset, rel, disc, hide=not a.no_hide)
    problem, task = _problem(a)
    check_problem(problem)
    if a.save:
        scene_file.save(
            a.save, problem.points, problem.labels, problem.camera, problem.query, problem.anchor, problem.goal
        )
    result = find_placement(problem, parts, seed=a.seed)
    out = {
        "found": result.found,
        "reason": result.reason,
        "query": problem.query,
        "anchor": problem.anchor,
        "goal": list(problem.goal),
        "preset": a.preset,
        "delta": None if result.delta is None else [round(float(v), 4) for v in result.delta],
        "realism": round(result.realism, 3),
        "goal_prob": round(result.goal_prob, 3),
    }
    if a.execute and task is not None and result.found:
        judged = judge(task, result, rel, disc, hide=not a.no_hide)
        out.update({k: v for k, v in judged.items() if k in ("successful", "stable", "moved")})
    with Viewer(
        live=a.step,
        port=a.port,
        step=a.step,
        title=f"plan: {problem.goal} of {problem.query} relative to {problem.anchor}",
    ) as v:
        v.look_at()
        if task is not None:
            v.world(task.world)
            v.task(dict(enumerate(task.names, start=1)), problem.query, problem.anchor, problem.goal)
        keep = above_floor(problem.points)
        v.cloud("cloud/scene", problem.points[keep], problem.labels[keep], 0.005, keep=True)
        show_plan(v, problem, result, world=None if task is None else task.world)
        out["page"] = v.save_html(os.path.join(a.out, "plan.html"), doc=__doc__)
    if a.json:
        print(json.dumps(out))
    else:
        for k, val in out.items():
            print(f"{k}: {val}")
    print(f"planned in {result.seconds:.2f} s", file=sys.stderr)
