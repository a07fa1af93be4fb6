"""Exercise 04: farthest-point sampling, how PointNet++ picks the centres of its neighbourhoods."""

import numpy as np
import torch

from ..models.pointnet import farthest_point_sample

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


def cases(student):
    for what, xyz, m in _clouds():
        got = student(xyz.clone(), m)
        got = torch.as_tensor(got)
        if got.shape != (xyz.shape[0], m):
            yield False, f"{what}: return (B, m) = ({xyz.shape[0]}, {m}) indices, not shape {tuple(got.shape)}"
            continue
        for b in range(xyz.shape[0]):
            bad = _replay(xyz, got, b)
            where = "the cloud's mean" if bad and bad[0] == 0 else "the centres chosen so far"
            yield (
                bad is None,
                (
                    f"{what}, cloud {b}: pick {bad[0]} is point {bad[1]}, {100 * bad[2]:.2f} cm from {where}; point"
                    f" {bad[3]} is {100 * bad[4]:.2f} cm away: "
                    + (
                        "the first centre is the point farthest from the mean"
                        if bad[0] == 0
                        else "each next centre maximises the distance to the nearest centre chosen so far (the minimum)"
                    )
                    if bad
                    else ""
                ),
            )
    xyz = _clouds()[0][1]
    reference = farthest_point_sample(xyz, 16)
    yield all(_replay(xyz, reference, b) is None for b in range(len(xyz))), "the toolkit's own picks break the rule"
