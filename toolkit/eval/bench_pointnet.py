"""`python -m toolkit bench pointnet`: discriminator scores per second for a batch of 100 candidate
poses, beside a naive reference of the same network and weights (Python-loop FPS, full distance
matrix and sort for the ball query, padded neighbourhoods), measured in the same run on the same inputs,
in alternating rounds (median round reported).

Two kinds of input: the headline uses the planner's own inputs (100 poses drawn from the prior on a
held-out kitchen scene, each with its contact region); "synthetic" uses random clouds (a 3 cm
Gaussian query in a 0.8 m cube of scene points), which hold fewer points per ball.
"""

import contextlib
import time

import numpy as np
import torch

from .. import config as C
from ..models import pointnet

BATCH = 100  # the planner's B (paper)


@contextlib.contextmanager
def naive_ops():
    fast = pointnet.farthest_point_sample, pointnet.group_and_pool
    pointnet.farthest_point_sample, pointnet.group_and_pool = (
        pointnet.naive_farthest_point_sample,
        pointnet.naive_group_and_pool,
    )
    try:
        yield
    finally:
        pointnet.farthest_point_sample, pointnet.group_and_pool = fast


def synthetic_inputs(batch, seed=0):
    g = torch.Generator().manual_seed(seed)
    q = torch.randn(batch, C.OBJ_POINTS, 3, generator=g) * 0.03
    r = (torch.rand(batch, C.SCENE_POINTS_MODEL, 3, generator=g) * 2 - 1) * 0.4
    return q, r


def scene_inputs(batch, rel, seed=0):
    """The discriminator's inputs for `batch` prior samples on eval scene `seed` (as the planner builds them)."""
    from ..models.networks import contact_region
    from ..planning import Problem, make_context, place
    from ..planning.parts import MDNSampler, UniformSampler
    from ..world.tasks import make_task

    ctx = make_context(Problem.of(make_task(seed)), seed)
    delta = (MDNSampler(rel) if rel is not None else UniformSampler()).sample(ctx, batch)
    moved = place(ctx.query, ctx.o_j, delta)
    c = moved.mean(1)
    return moved - c.unsqueeze(1), contact_region(ctx.scene_rest, c, C.SCENE_POINTS_MODEL, ctx.gen)


def _rate(model, q, r, repeats):
    with torch.no_grad():
        t = time.perf_counter()
        for _ in range(repeats):
            model(q, r)
        return repeats * len(q) / (time.perf_counter() - t)


def compare(model, q, r, rounds=7):
    """Fast and naive rates on the same inputs, measured in alternating rounds (so that a slow
    spell of the machine hits both) and reported as the median round; and whether they score alike."""
    fast, naive = [], []
    with torch.no_grad():
        model(q, r)  # warm-up
        fast_scores = model(q, r)
        with naive_ops():
            same = torch.allclose(model(q, r), fast_scores, atol=1e-5)
    for _ in range(rounds):
        fast.append(_rate(model, q, r, repeats=10))
        with naive_ops():
            naive.append(_rate(model, q, r, repeats=1))
    f, n = float(np.median(fast)), float(np.median(naive))
    return {
        "poses_per_s": f,
        "naive_poses_per_s": n,
        "ratio": f / n,
        "rounds": rounds,
        "ratio_range": [min(fast) / max(naive), max(fast) / min(naive)],
        "naive_gives_same_scores": bool(same),
    }


def bench_pointnet(rounds: int = 7) -> dict:
    """Discriminator scores per second for B = 100 poses, fast against naive, on the planner's inputs
    and on synthetic ones; `rounds` alternating rounds of each."""

    before = torch.get_num_threads()
    torch.set_num_threads(2)  # the benchmark's threads, whatever the command's
    try:
        return _bench_pointnet(rounds)
    finally:
        torch.set_num_threads(before)


def _bench_pointnet(rounds: int) -> dict:
    from ..models import Discriminator, load_models

    try:
        rel, model = load_models()
        weights = "checkpoints/"
    except (FileNotFoundError, ValueError):
        rel, model, weights = None, Discriminator().eval(), "random init (prior: uniform samples)"
    out = compare(model, *scene_inputs(BATCH, rel), rounds)
    out.update(
        batch=BATCH,
        points_per_pose=C.OBJ_POINTS + C.SCENE_POINTS_MODEL,
        threads=2,
        weights=weights,
        inputs="100 prior samples on eval scene 0 with their contact regions",
    )
    out["synthetic"] = compare(model, *synthetic_inputs(BATCH), rounds)
    return out
