"""Exercise 04: farthest-point sampling, how PointNet++ picks the centres of its neighbourhoods."""

import numpy as np
import torch

TIE = 1e-6  # our choice (m^2): a pick within this of the farthest squared distance follows the rule (float32 sums)

NUMBER, NAME = "04", "farthest_point_sample"

STARTER = '''"""Exercise 04 (lesson 04, PointNet++): farthest-point sampling.

A set-abstraction layer of PointNet++ first picks m centres spread over the cloud: the first is
the point farthest from the cloud's mean, and each next one is the point farthest from all the
centres chosen so far (its distance to the nearest chosen centre is the largest).

Grade it: python -m toolkit check 04 --file THIS_FILE
"""

import torch


def farthest_point_sample(xyz: torch.Tensor, m: int) -> torch.Tensor:
    """xyz (B, N, 3) -> (B, m) long indices into each cloud's points, in the order chosen.

    For each cloud: start at the point farthest from the cloud's mean; keep, for every point, its
    distance to the nearest centre chosen so far (start at infinity, take the minimum with the
    distance to each new centre), and choose next the point where that distance is largest.

    Hints: ((xyz - c) ** 2).sum(-1) gives squared distances to a centre c (B, 1, 3);
    torch.minimum, .argmax(1); torch.arange(B) indexes one point of each cloud.
    """
    raise NotImplementedError
'''


def _clouds():
    """Real object clouds of the tasks' scenes (three to a batch, 128 points each), and a tiny one."""
    from .stage import tasks_with_goal

    out = []
    for s, task in tasks_with_goal(("left_of", "right_of"), 3):
        obs, g = task.obs, np.random.default_rng(s)
        batch = []
        for k in (task.query, task.anchor):
            x = obs.points[obs.labels == k]
            batch.append(x[g.choice(len(x), 128, replace=len(x) < 128)])
        out.append((f"the query and anchor clouds of task {s}", torch.tensor(np.stack(batch)), 16))
    line = torch.tensor([[[0.0, 0, 0], [0.1, 0, 0], [0.25, 0, 0], [0.3, 0, 0], [0.32, 0, 0], [0.6, 0, 0]]])
    out.append(("six points on a line", line, 4))
    return out


def _replay(xyz, idx, b):
    """The first pick of cloud b that does not follow the rule: (pick, chosen, its distance, best, its distance)."""
    x = xyz[b].double()
    dist = ((x - x.mean(0)) ** 2).sum(-1)
    for i, k in enumerate(idx[b].tolist()):
        best = int(dist.argmax())
        if not (0 <= k < len(x)) or float(dist[k]) < float(dist[best]) - TIE:
            return i, k, float(dist[k]) ** 0.5 if 0 <= k < len(x) else float("nan"), best, float(dist[best]) ** 0.5
        d = ((x - x[k]) ** 2).sum(-1)
        dist = d if i == 0 else torch.minimum(dist, d)
    return None


OWN = ("toolkit.models.pointnet.farthest_point_sample",)


def _fps(xyz, m, first="mean", running=True, pick="argmax") -> torch.Tensor:
    """Farthest-point sampling as the docstring states it, and as a mistake would do it instead: the
    first centre point 0 or the point farthest from the origin, the distance to the last centre only
    in place of the running minimum, the nearest point in place of the farthest."""
    x = torch.as_tensor(xyz, dtype=torch.float32)
    b, n, _ = x.shape
    rows = torch.arange(b)
    start = {"mean": x.mean(1, keepdim=True), "origin": torch.zeros(b, 1, 3)}.get(first)
    far = torch.zeros(b, dtype=torch.long) if start is None else ((x - start) ** 2).sum(-1).argmax(1)
    idx, dist = torch.zeros(b, m, dtype=torch.long), torch.full((b, n), float("inf"))
    for i in range(m):
        idx[:, i] = far
        d = ((x - x[rows, far][:, None]) ** 2).sum(-1)
        dist = torch.minimum(dist, d) if running else d
        far = dist.argmax(1) if pick == "argmax" else dist.masked_fill(dist == 0, float("inf")).argmin(1)
    return idx


MISTAKES = [
    (
        lambda x, m: _fps(x, m, first="zero"),
        "you start at point 0: the first centre is the point farthest from the mean",
    ),
    (
        lambda x, m: _fps(x, m, first="origin"),
        "you start at the point farthest from the origin: the first centre is the one farthest from the cloud's mean",
    ),
    (
        lambda x, m: _fps(x, m, running=False),
        "you measure the distance to the last centre only: keep each point's distance to the nearest of all the"
        " centres chosen so far (the running minimum), and pick where that is largest",
    ),
    (
        lambda x, m: _fps(x, m, pick="argmin"),
        "you pick the nearest point, not the farthest: the next centre maximises the distance (argmax)",
    ),
]


def cases() -> list:
    return [{"what": what, "args": (xyz, m)} for what, xyz, m in _clouds()]


def matches(case, answer, want) -> bool:
    got = torch.as_tensor(answer) if not isinstance(answer, torch.Tensor) else answer
    return tuple(got.shape) == tuple(want.shape) and torch.equal(got.long(), want.long())


def judge(case, answer) -> tuple:
    what, (xyz, m) = case["what"], case["args"]
    try:
        got = torch.as_tensor(answer)
    except (TypeError, ValueError, RuntimeError):
        return False, f"{what}: return a tensor of indices, not {type(answer).__name__}"
    if tuple(got.shape) != (xyz.shape[0], m):
        return False, f"{what}: return (B, m) = ({xyz.shape[0]}, {m}) indices, not shape {tuple(got.shape)}"
    for b in range(xyz.shape[0]):
        bad = _replay(xyz, got, b)
        if bad:
            where = "the cloud's mean" if bad[0] == 0 else "the nearest centre chosen so far"
            return False, (
                f"{what}, cloud {b}: pick {bad[0]} is point {bad[1]}, {100 * bad[2]:.2f} cm from {where}; point"
                f" {bad[3]} is {100 * bad[4]:.2f} cm from it"
            )
    return True, ""
