"""`plan`: plan a placement on a task (by seed) or on a saved scene, print the result and write the
viewer page with every iteration (samples coloured by cost, elites, the final placement).

A goal (--goal, or the task's own) is a command of one step; --command gives steps in words, the
objects named by what the camera saw.  Either way the steps are planned one after another on the
imagined scene (language.plan_steps)."""

import json
import os
import sys

from .. import config as C
from ..options import seed, segment_id, writable_dir, writable_file
from ..planning.settings import DEFAULT_PRESET, PRESET_HELP
from . import COMMANDS
from .shared import (
    add_goal_or_command,
    add_live_viewer,
    add_models,
    add_no_hide,
    add_object_set,
    add_user_object,
    goal_of,
    user_object,
)


def add_commands(sub):
    p = sub.add_parser("plan", help=COMMANDS["plan"][1])
    p.add_argument("--seed", type=seed, default=0, help="task seed (a kitchen with held-out objects) and plan seed")
    p.add_argument("--scene", default=None, help="a saved scene .npz (from --save) instead of --seed")
    p.add_argument("--query", type=segment_id, default=None, help="segment id of the object to move")
    p.add_argument("--anchor", type=segment_id, default=None, help="segment id of the reference object")
    add_goal_or_command(
        p,
        "comma-separated predicates, e.g. right_of or left_of,near",
        'a command in words instead of --query/--anchor/--goal, e.g. "put the red mug left of the yellow box";'
        " objects are named by what the camera saw (their category and colour)",
    )
    p.add_argument("--preset", default=DEFAULT_PRESET, help=f"the planner's parts: {PRESET_HELP}")
    add_models(p, discriminator=True)
    add_object_set(p, C.SHOWN_OBJECT_SET)
    add_user_object(p)
    p.add_argument("--out", default="out/plan", help="where plan.html goes")
    p.add_argument("--save", default=None, help="save the sensed scene to this .npz")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    add_no_hide(p)
    p.add_argument(
        "--execute",
        action="store_true",
        help="then the Panda picks and places it in MuJoCo, planning as the arm plans, and physics judges"
        " (--seed only)",
    )
    add_live_viewer(p)
    p.set_defaults(fn=main)


def _problem(a, user=None):
    """The problem (and the task, for --seed; and the segments' colours) with --query, --anchor and
    --goal applied."""
    from ..language import world_colours
    from ..planning import Problem
    from ..world import scene_file
    from ..world.tasks import make_task
    from ..world.user_object import for_command

    task = None
    if a.scene:
        s = scene_file.load(a.scene)
        problem, colours = Problem(s.points, s.labels, s.query, [(s.goal, s.anchor)], s.camera), s.colours
    else:
        task = make_task(a.seed, object_set=a.objects)
        task = task if user is None else for_command(task, user)
        problem, colours = Problem.of(task), world_colours(task.world)
    anchor = problem.anchor if a.anchor is None else a.anchor
    problem.query = problem.query if a.query is None else a.query
    problem.terms = ((goal_of(a.goal) or problem.goal, anchor),)
    return problem, task, colours


def _command(a, problem, task, colours, rel, user=None):
    """The command to plan and the names of the objects: the words of --command parsed (objects
    named by what the camera saw; a user's object by its file's name), or the goal as one step
    (objects named by the simulator, or by their segment ids)."""
    from ..language import name_segments, one_step, parse, with_own_name
    from ..models.classifier import load_classifier
    from ..planning.problem import check_problem

    if a.command is None:
        check_problem(problem)
        names = {k: n.replace("_", " ") for k, n in enumerate(task.names, start=1)} if task is not None else {}
        return None, one_step(problem.query, problem.anchor, problem.goal), names
    if any(x is not None for x in (a.query, a.anchor, a.goal)):
        raise ValueError("give either --command or --query/--anchor/--goal, not both")
    if colours is None:
        raise ValueError(f"{a.scene!r} keeps no colours, which naming needs; save the scene again with `plan --save`")
    _, clf = load_classifier(a.checkpoints)
    seen = name_segments(problem.points, problem.labels, colours, rel, clf)
    seen = seen if user is None else with_own_name(seen, task.query, user.name)
    return seen, parse(a.command, seen), {p.segment: p.name for p in seen}


def _understood(a, problem, task, colours, rel, user=None):
    """_command, and with --json a refused command also printed as {"understood": false, "error": ...}
    (the exit status is 2 either way)."""
    from ..language import CommandError

    try:
        return _command(a, problem, task, colours, rel, user)
    except CommandError as e:
        if a.json:
            print(json.dumps({"command": a.command, "understood": False, "error": str(e)}))
        raise


def _row(result) -> dict:
    return {
        "found": result.found,
        "reason": result.reason,
        "delta": None if result.delta is None else [round(float(v), 4) for v in result.delta],
        "realism": round(result.realism, 3),
        "goal_prob": round(result.goal_prob, 3),
    }


def main(a):

    from ..language import plan_steps
    from ..models import load_models
    from ..planning import preset
    from ..world import scene_file

    if a.execute and a.scene:
        raise ValueError("--execute moves the object in the simulated kitchen: give --seed (a saved scene has none)")
    user = user_object(a)
    writable_dir(a.out)
    if a.save:
        writable_file(a.save)
    rel, disc = load_models(a.checkpoints, a.discriminator)
    parts = preset(a.preset, rel, disc, hide=not a.no_hide)
    problem, task, colours = _problem(a, user)
    seen, command, names = _understood(a, problem, task, colours, rel, user)
    if a.save:
        scene_file.save(
            a.save, problem.points, problem.labels, problem.camera, problem.query, problem.anchor, problem.goal, colours
        )
    if a.execute:
        return _execute(a, task, command, names, (rel, disc))
    plans = plan_steps(problem.points, problem.labels, problem.camera, command, parts, a.seed)
    rows = []
    for step, (_, result) in zip(command.steps, plans):
        rows.append({"query": step.query, "terms": [[list(g), an] for g, an in step.terms], **_row(result)})
    out = _goal_result(a, problem, rows[0]) if seen is None else _command_result(a, seen, command, rows, names)
    out["page"] = _page(a, task, problem, command, plans, names)
    print(json.dumps(out) if a.json else "\n".join(f"{k}: {v}" for k, v in out.items()))
    print(f"planned in {sum(r.seconds for _, r in plans):.2f} s", file=sys.stderr)


def _execute(a, task, command, names, models) -> None:
    """--execute: the command carried out by the Panda (cli/carried.py), each step's outcome by name."""
    from .carried import carried_out, step_json

    say = (lambda s: print(s, file=sys.stderr)) if a.json else print
    page, title = os.path.join(a.out, "plan.html"), f"plan: {a.command or command.text}"
    out, page = carried_out(task, command, names, models, page, title, say, a.step, a.port, a.step)
    steps = [step_json(s, names) for s in out.steps]
    result = {**steps[0]} if len(command.steps) == 1 else {"steps": steps}
    result.update(every_goal_holds=out.success, page=page)
    print(json.dumps(result) if a.json else "\n".join(f"{k}: {v}" for k, v in result.items()))


def _goal_result(a, problem, row) -> dict:
    row = {k: v for k, v in row.items() if k not in ("query", "terms")}
    return {"query": problem.query, "anchor": problem.anchor, "goal": list(problem.goal), "preset": a.preset, **row}


def _command_result(a, seen, command, rows, names) -> dict:
    if not a.json:
        print("objects: " + ", ".join(f"{p.name} ({p.segment})" for p in seen))
        print("parse:\n" + command.describe(names))
    return {
        "command": a.command,
        "understood": True,
        "objects": {str(p.segment): p.name for p in seen},
        "parse": [s.describe(names) for s in command.steps],
        "steps": rows,
        "found": all(r["found"] for r in rows) and len(rows) == len(command.steps),
    }


def _page(a, task, problem, command, plans, names) -> str:
    """plan.html: the scene, the cloud and each step's iterations (live with --step)."""
    from ..viewer import Viewer, save, show_plan
    from ..viewer.drawing import above_floor

    with Viewer(live=a.step, port=a.port, step=a.step, title=f"plan: {a.command or command.text}") as v:
        v.look_at()
        if task is not None:
            v.world(task.world)
        first = command.steps[0]
        if names:
            v.task(names, first.query, first.terms[0][1], first.terms[0][0])
        keep = above_floor(problem.points)
        v.cloud("cloud/scene", problem.points[keep], problem.labels[keep], 0.005, keep=True)
        for k, (prob, result) in enumerate(plans, start=1):
            if len(command.steps) > 1:
                v.step(f"step {k} of {len(command.steps)}: {command.steps[k - 1].describe(names)}")
            show_plan(v, prob, result, name=f"plan/step{k}", world=None if task is None else task.world)
        return save(v.recording(), os.path.join(a.out, "plan.html"), doc=__doc__)
