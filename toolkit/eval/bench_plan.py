"""`python -m toolkit bench plan`: wall time of one full plan (full_lf100, B = 100) over 20 tasks, 2 threads."""

import numpy as np
import torch

from .. import config as C
from ..models import load_models
from ..planning import Problem, find_placement, preset
from ..world import seeds
from ..world.tasks import make_task


def bench_plan(
    scenes: int = 20, hide: bool = True, checkpoints: str | None = None, object_set: str = C.SHOWN_OBJECT_SET
) -> dict:
    """Median and 90th percentile of the plan time over `scenes` tasks of the object set (plan's
    default), after one warm-up plan."""
    torch.set_num_threads(2)
    rel, disc = load_models(checkpoints)
    full = preset("full_lf100", rel, disc, hide)
    problems = [Problem.of(make_task(seeds.BENCH_TASKS + s, object_set=object_set)) for s in range(scenes)]
    find_placement(problems[0], full, seed=0)  # warm-up
    times, found = [], 0
    for s, problem in enumerate(problems):
        r = find_placement(problem, full, seed=s)
        times.append(r.seconds)
        found += r.found
    s = full.settings
    return {
        "objects": object_set,
        "median_s": float(np.median(times)),
        "p90_s": float(np.percentile(times, 90)),
        "scenes": scenes,
        "found": found / scenes,
        "batch": s.batch,
        "iterations": s.iters,
        "threads": 2,
        "hide": hide,
    }
