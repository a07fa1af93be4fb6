"""`plan`: plan a placement on a task (by seed) or on a saved scene, print the result and write the
viewer page with every iteration (samples coloured by cost, elites, the final placement)."""

import json
import os
import sys

from ..options import port, segment_id, writable_dir, writable_file
from ..planning.settings import PRESET_HELP
from . import COMMANDS
from .evaluate import NO_HIDE_HELP


def add_commands(sub):
    p = sub.add_parser("plan", help=COMMANDS["plan"][1])
    p.add_argument("--seed", type=int, default=0, help="task seed (a kitchen with held-out objects) and plan seed")
    p.add_argument("--scene", default=None, help="a saved scene .npz (from --save) instead of --seed")
    p.add_argument("--query", type=segment_id, default=None, help="segment id of the object to move")
    p.add_argument("--anchor", type=segment_id, default=None, help="segment id of the reference object")
    p.add_argument("--goal", default=None, help="comma-separated predicates, e.g. right_of or left_of,near")
    p.add_argument(
        "--command",
        default=None,
        help='a command in words instead of --query/--anchor/--goal, e.g. "put the red mug left of the yellow box";'
        " objects are named by what the camera saw (their category and colour)",
    )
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
    """The problem (and the task, for --seed; and the segments' colours) with --query, --anchor and
    --goal applied."""
    from ..language import world_colours
    from ..planning import Problem
    from ..world import scene_file
    from ..world.tasks import make_task

    task = None
    if a.scene:
        s = scene_file.load(a.scene)
        problem, colours = Problem(s.points, s.labels, s.query, s.anchor, s.goal, s.camera), s.colours
    else:
        task = make_task(a.seed)
        problem, colours = Problem.of(task), world_colours(task.world)
    if a.query is not None:
        problem.query = a.query
    if a.anchor is not None:
        problem.anchor = a.anchor
    if a.goal is not None:
        problem.goal = tuple(g.strip() for g in a.goal.split(",") if g.strip())
    if task is not None:
        task.query, task.anchor, task.goal = problem.query, problem.anchor, problem.goal
    return problem, task, colours


def _commanded(a, problem, colours, rel, parts):
    """--command: the perceived names, the parse, and a plan per step (on the imagined scene)."""
    from ..language import name_segments, parse, plan_steps
    from ..models.classifier import load_classifier

    if any(x is not None for x in (a.query, a.anchor, a.goal)):
        raise ValueError("give either --command or --query/--anchor/--goal, not both")
    if colours is None:
        raise ValueError(f"{a.scene!r} keeps no colours, which naming needs; save the scene again with `plan --save`")
    _, clf = load_classifier(a.checkpoints)
    seen = name_segments(problem.points, problem.labels, colours, rel, clf)
    command = parse(a.command, seen)
    return seen, command, plan_steps(problem.points, problem.labels, problem.camera, command, parts, a.seed)


def _result_json(result) -> dict:
    return {
        "found": result.found,
        "reason": result.reason,
        "delta": None if result.delta is None else [round(float(v), 4) for v in result.delta],
        "realism": round(result.realism, 3),
        "goal_prob": round(result.goal_prob, 3),
    }


def main(a):
    import torch

    from ..eval.judge import judge
    from ..models import load_models
    from ..planning import find_placement, preset
    from ..planning.planner import check_problem
    from ..viewer import Viewer, save, show_plan
    from ..viewer.drawing import above_floor
    from ..world import scene_file

    torch.set_num_threads(2)
    writable_dir(a.out)
    if a.save:
        writable_file(a.save)
    rel, disc = load_models(a.checkpoints, a.discriminator)
    parts = preset(a.preset, rel, disc, hide=not a.no_hide)
    problem, task, colours = _problem(a)
    if a.command is None:
        check_problem(problem)
    if a.save:
        scene_file.save(
            a.save, problem.points, problem.labels, problem.camera, problem.query, problem.anchor, problem.goal, colours
        )
    if a.command is not None:
        return _main_command(a, problem, task, colours, rel, disc, parts)
    result = find_placement(problem, parts, seed=a.seed)
    out = {
        "query": problem.query,
        "anchor": problem.anchor,
        "goal": list(problem.goal),
        "preset": a.preset,
        **_result_json(result),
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
        out["page"] = save(v.recording(), os.path.join(a.out, "plan.html"), doc=__doc__)
    _print(a, out)
    print(f"planned in {result.seconds:.2f} s", file=sys.stderr)


def _print(a, out):
    if a.json:
        print(json.dumps(out))
    else:
        for k, val in out.items():
            print(f"{k}: {val}")


def _main_command(a, problem, task, colours, rel, disc, parts):
    """plan --command: every step planned in turn on the imagined scene, and shown."""
    from ..eval.judge import teleport_and_settle
    from ..viewer import Viewer, save, show_plan
    from ..viewer.drawing import above_floor

    seen, command, plans = _commanded(a, problem, colours, rel, parts)
    names = {p.segment: p.name for p in seen}
    if not a.json:
        print("objects: " + ", ".join(f"{p.name} ({p.segment})" for p in seen))
        print("parse:\n" + command.describe(names))
    steps = []
    for step, (_, result) in zip(command.steps, plans):
        row = {"query": step.query, "terms": [[list(g), an] for g, an in step.terms], **_result_json(result)}
        if a.execute and task is not None and result.found and len(command.steps) == 1:
            (goal, anchor), *more = step.terms
            settled = teleport_and_settle(
                task.world, step.query, anchor, goal, result.delta, result.o_j, result.query_centroid, more=more
            )
            row.update(successful=settled.goal_holds, stable=settled.stable, moved=round(settled.moved, 4))
        steps.append(row)
    out = {
        "command": a.command,
        "objects": {str(p.segment): p.name for p in seen},
        "parse": [s.describe(names) for s in command.steps],
        "steps": steps,
        "found": all(r["found"] for r in steps) and len(steps) == len(command.steps),
    }
    with Viewer(live=a.step, port=a.port, step=a.step, title=f"plan: {a.command}") as v:
        v.look_at()
        if task is not None:
            v.world(task.world)
        first = command.steps[0]
        v.task(names, first.query, first.terms[0][1], first.terms[0][0])
        keep = above_floor(problem.points)
        v.cloud("cloud/scene", problem.points[keep], problem.labels[keep], 0.005, keep=True)
        for k, (prob, result) in enumerate(plans, start=1):
            v.step(f"step {k} of {len(command.steps)}: {command.steps[k - 1].describe(names)}")
            show_plan(v, prob, result, name=f"plan/step{k}", world=None if task is None else task.world)
        out["page"] = save(v.recording(), os.path.join(a.out, "plan.html"), doc=__doc__)
    _print(a, out)
