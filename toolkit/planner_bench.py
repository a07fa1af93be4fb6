"""`python -m toolkit bench plan`: wall time of one full plan (full_lf100, B = 100) over 20 scenes, 2 threads."""
import numpy as np
import torch

from . import config as C


def bench_plan(a):
    from . import eval_planner as E, evaluate, parts
    from .planner import find_placement
    torch.set_num_threads(2)
    rel, disc = evaluate.load_models("checkpoints")
    full = parts.preset("full_lf100", rel, disc)
    n = a.scenes or (3 if C.QUICK else 20)
    scenes = [E.eval_scene(900_000 + s) for s in range(n)]
    find_placement(scenes[0].problem, full, seed=0)            # warm-up
    times, found = [], 0
    for s, sc in enumerate(scenes):
        r = find_placement(sc.problem, full, seed=s)
        times.append(r.seconds)
        found += r.found
    return {"median_s": float(np.median(times)), "p90_s": float(np.percentile(times, 90)), "scenes": n,
            "found": found / n, "batch": C.BATCH, "iterations": C.N_ITERS, "threads": 2, "hide": C.HIDE_OCCLUDED}
