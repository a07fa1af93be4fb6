"""`python -m toolkit bench pointnet`: discriminator scores per second for a batch of 100 candidate
poses, beside a naive reference of the same network and weights (Python-loop FPS, full distance
matrix and sort for the ball query, padded neighbourhoods), measured in the same run on the same inputs."""
import contextlib
import time

import torch

from . import config as C
from . import pointnet


@contextlib.contextmanager
def naive_ops():
    fast = pointnet.farthest_point_sample, pointnet.group_and_pool
    pointnet.farthest_point_sample, pointnet.group_and_pool = pointnet.naive_farthest_point_sample, pointnet.naive_group_and_pool
    try:
        yield
    finally:
        pointnet.farthest_point_sample, pointnet.group_and_pool = fast


def _inputs(batch, seed=0):
    g = torch.Generator().manual_seed(seed)
    q = torch.randn(batch, C.OBJ_POINTS, 3, generator=g) * 0.03
    r = (torch.rand(batch, C.SCENE_POINTS_MODEL, 3, generator=g) * 2 - 1) * 0.4
    return q, r


def _rate(model, q, r, repeats):
    with torch.no_grad():
        model(q, r)                      # warm-up
        t = time.perf_counter()
        for _ in range(repeats):
            model(q, r)
        return repeats * len(q) / (time.perf_counter() - t)


def bench_pointnet(a):
    from .models import Discriminator
    torch.set_num_threads(2)
    model = Discriminator().eval()
    try:
        from . import checkpoint
        checkpoint.load("checkpoints/discriminator.pt", model)
        weights = "checkpoints/discriminator.pt"
    except (FileNotFoundError, ValueError):
        weights = "random init"
    q, r = _inputs(C.BATCH)
    fast = _rate(model, q, r, repeats=3 if C.QUICK else 20)
    with torch.no_grad():
        fast_scores = model(q, r)
    with naive_ops():
        naive = _rate(model, q, r, repeats=1 if C.QUICK else 3)
        with torch.no_grad():
            same = torch.allclose(model(q, r), fast_scores, atol=1e-5)
    return {"poses_per_s": fast, "naive_poses_per_s": naive, "ratio": fast / naive, "batch": C.BATCH,
            "points_per_pose": C.OBJ_POINTS + C.SCENE_POINTS_MODEL, "threads": 2, "weights": weights,
            "naive_gives_same_scores": bool(same)}

