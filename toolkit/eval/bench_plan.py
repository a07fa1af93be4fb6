"""`python -m toolkit bench plan`: wall time of one full plan (full_lf100, B = 100) over 20 tasks and over 10
goals of two anchors, 2 threads."""

import numpy as np
import torch

from .. import config as C
from ..models import load_models
from ..planning import Problem, find_placement, preset
from ..planning.settings import DEFAULT_PRESET
from ..world import seeds
from ..world.goal_tasks import make_goal_task
from ..world.tasks import make_task
from .goals import goal_problem


def _times(problems, parts) -> tuple:
    """Plan times and how many plans found a placement; plan k has seed k."""
    results = [find_placement(problem, parts, seed=k) for k, problem in enumerate(problems)]
    return [r.seconds for r in results], sum(r.found for r in results)


def bench_plan(
    scenes: int = 20,
    hide: bool = True,
    checkpoints: str | None = None,
    object_set: str = C.SHOWN_OBJECT_SET,
    goals: int = 10,
) -> dict:
    """Median and 90th percentile of the plan time over `scenes` tasks of the object set (plan's
    default), after one warm-up plan; the same for `goals` goals over two anchors (eval goals')."""
    rel, disc = load_models(checkpoints)
    full = preset(DEFAULT_PRESET, rel, disc, hide)
    problems = [Problem.of(make_task(seeds.BENCH_TASKS + s, object_set=object_set)) for s in range(scenes)]
    two = [goal_problem(make_goal_task(seeds.BENCH_TASKS + s, C.LAYOUT, object_set)) for s in range(goals)]
    find_placement(problems[0], full, seed=0)  # warm-up
    times, found = _times(problems, full)
    goal_times, goals_found = _times(two, full)
    s = full.settings
    return {
        "objects": object_set,
        "median_s": float(np.median(times)),
        "p90_s": float(np.percentile(times, 90)),
        "scenes": scenes,
        "found": found / scenes,
        "goals_median_s": float(np.median(goal_times)) if goals else None,
        "goals_p90_s": float(np.percentile(goal_times, 90)) if goals else None,
        "goals": goals,
        "goals_found": goals_found / goals if goals else None,
        "batch": s.batch,
        "iterations": s.iters,
        "threads": torch.get_num_threads(),
        "hide": hide,
    }
