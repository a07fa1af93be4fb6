"""An exercise's pipeline stage: the planner with the toolkit's part and with the student's, on the
same tasks and seeds, each plan judged as Table 1 judges it, both placements drawn."""

import dataclasses
import functools

from ..eval.judge import judge
from ..eval.setup import job_models
from ..models.checkpoint import folder
from ..planning import Problem, find_placement, parts
from ..planning.settings import DEFAULT_PRESET
from ..world import seeds
from ..world.tasks import make_task
from .page import panel, placements_page

STAGE_ITERS = 2  # our choice: CEM iterations in a check's plans (the planner's default is more) ...
STAGE_TASKS = 2  # ... on this many tasks, so that a check stays under 20 s


@functools.cache
def tasks_with_goal(goals: tuple, n: int, first: int = 0) -> list:
    """The first n evaluation tasks (eval seed 0, from task `first` on) whose goal is one of `goals`."""
    out, s = [], first
    while len(out) < n:
        task = make_task(seeds.eval_task(0, s))
        if task.goal[0] in goals:
            out.append((s, task))
        s += 1
    return out


def models():
    """The shipped models (loaded once)."""
    from ..eval.setup import EvalSetup

    return job_models(EvalSetup(checkpoints=folder()))


def plan_beside(tasks: list, swap, out: str, number: str, title: str, reference=None) -> tuple:
    """Plan each (index, task) with full_lf100 (or reference(preset)) and with swap(preset) (the
    student's part in it); returns (the line comparing found predicates and successful plans, the page)."""
    rel, disc = models()
    count = {"toolkit": [0, 0], "yours": [0, 0]}
    panels = []
    for s, task in tasks:
        placed = {}
        for who in ("toolkit", "yours"):
            preset = parts.preset(DEFAULT_PRESET, rel, disc)
            preset.settings = dataclasses.replace(preset.settings, iters=STAGE_ITERS)
            if who == "yours":
                preset = swap(preset)
            elif reference is not None:
                preset = reference(preset)
            res = find_placement(Problem.of(task), preset, seed=s)
            row = judge(task, res, rel, disc)
            count[who][0] += row["found_predicates"]
            count[who][1] += row["successful"]
            placed[who] = res.placed if res.found else None
        goal = f"{task.names[task.query - 1]} {task.goal[0]} {task.names[task.anchor - 1]}"
        panels.append(panel(task, f"task {s}: {goal}", placed))
    n = len(tasks)
    line = (
        f"on {n} tasks, found predicates / successful after 500 physics steps: toolkit {count['toolkit'][0]} / "
        f"{count['toolkit'][1]}, yours {count['yours'][0]} / {count['yours'][1]}"
    )
    page = placements_page(f"{out}/check_{number}.html", title, [line], panels)
    return line, page
