"""A tiny PointNet++ (Qi et al. 2017) in plain torch, batched over candidates.

    SA(x) : c = FPS(x, M);  N(c) = ballquery(c, r, S);  h_c = max_{p in N(c)} MLP([(p - c) / r, f_p])
    global: h = max_p MLP([p / r_2, f_p])

Offsets enter each MLP in units of that layer's radius: in metres they would be ~0.01, too
small beside the biases for the network to resolve the millimetres a contact is made of.

Every function takes a batch (B, N, 3): the planner scores B = 100 candidate
poses in one call.  Speed: on the planner's inputs a ball holds ~9 points on average, not
S = 16 (the scene region is sparse), so neighbourhoods are kept as a list of (centre, point)
pairs (`ball_pairs`), the MLP runs on those pairs only and a scatter-max pools them; the padded
(B, M, S) form (`ball_query`) gives the same result, with the padding's duplicates run through
the MLP.
"""

import numpy as np
import torch
from torch import nn


def farthest_point_sample(xyz, m):
    """(B, N, 3) -> (B, m) indices: each new point is the one farthest from those chosen.
    A loop of m small steps: it runs in NumPy, whose overhead per operation on arrays this small
    is a fraction of torch's; each step's squared distances are |p|^2 - 2 p.c + |c|^2, one batched
    (N, 3) x (3, 1) product (fewer passes over the points than three coordinate differences)."""
    x = xyz.detach().cpu().numpy()
    b, n, _ = x.shape
    ones = np.ones(3, np.float32)  # sums over the axis of 3 as products: NumPy's
    sq = (x * x) @ ones  # .sum(-1) and .mean(1) are 20x slower here; |p|^2, (B, N)
    idx = np.empty((b, m), np.int64)
    dist = np.full((b, n), np.inf, np.float32)
    dot = np.empty((b, n, 1), np.float32)
    d = dot[..., 0]  # a view: (B, N)
    mean = np.ones((1, n), np.float32) @ x / n  # (B, 1, 3)
    far = (((x - mean) ** 2) @ ones).argmax(1)  # start: farthest from the mean
    rows = np.arange(b)
    for i in range(m):
        idx[:, i] = far
        np.matmul(x, x[rows, far][:, :, None], out=dot)  # p.c
        d *= -2
        d += sq
        d += sq[rows, far][:, None]
        np.minimum(dist, d, out=dist)
        far = dist.argmax(1)
    return torch.from_numpy(idx).to(xyz.device)


def ball_query(xyz, centers, radius, s):
    """Indices (B, M, s) of the s nearest points within radius of each centre, padded with the nearest.
    (Nearest rather than first-found: the result does not depend on the order of the points.)"""
    d2 = torch.cdist(centers, xyz).pow_(2)  # (B, M, N)
    d2, idx = d2.topk(s, dim=-1, largest=False, sorted=True)
    return torch.where(d2 <= radius * radius, idx, idx[..., :1])


def sq_norm(x):
    """|x|^2 over the last axis (of 3), as a product: a sum over so short an axis is 2x slower."""
    return (x * x) @ x.new_ones(3)


def ball_pairs(xyz, centers, radius, s):
    """The same neighbourhoods as ball_query, without padding: flat indices (row into the B*M
    centres, col into the B*N points) of each centre's in-ball points, the s nearest where more."""
    b, m, n = centers.shape[0], centers.shape[1], xyz.shape[1]
    d2 = torch.baddbmm(sq_norm(xyz).unsqueeze(1), centers, xyz.transpose(1, 2), alpha=-2)
    d2 = d2.add_(sq_norm(centers).unsqueeze(-1)).view(b * m, n)  # |c|^2 - 2 c.p + |p|^2
    row, col = (d2 <= radius * radius).nonzero(as_tuple=True)
    crowded = torch.bincount(row, minlength=b * m) > s
    big = crowded.nonzero()[:, 0]
    if len(big):  # crowded balls: only the s nearest (non-negative
        near = d2[big].clamp_min_(0).view(torch.int32).topk(s, dim=1, largest=False, sorted=False).indices
        keep = ~crowded[row]  # floats sort as their int32 bits)
        row, col = torch.cat([row[keep], big.repeat_interleave(s)]), torch.cat([col[keep], near.reshape(-1)])
    return row, col + (row // m) * n


def gather(x, idx):
    """x (B, N, C), idx (B, ...) -> (B, ..., C)."""
    b = x.shape[0]
    flat = idx.reshape(b, -1)
    out = torch.gather(x, 1, flat.unsqueeze(-1).expand(-1, -1, x.shape[-1]))
    return out.reshape(*idx.shape, x.shape[-1])


def mlp(sizes, norm=False):
    """Shared MLP: Linear + ReLU layers (LayerNorm only in the small heads: it is slow on many rows)."""
    layers = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b)] + ([nn.LayerNorm(b)] if norm else []) + [nn.ReLU(inplace=True)]
    return nn.Sequential(*layers)


class SetAbstraction(nn.Module):
    """One SA layer: FPS centres, ball neighbourhoods, shared MLP, max-pool."""

    def __init__(self, m, radius, s, c_in, widths):
        super().__init__()
        self.m, self.radius, self.s = m, radius, s
        self.mlp = mlp([c_in + 3, *widths])

    def forward(self, xyz, feat=None):
        centers = gather(xyz, farthest_point_sample(xyz, self.m))  # (B, M, 3)
        return centers, group_and_pool(self, xyz, feat, centers)


def group_and_pool(sa, xyz, feat, centers, pairs=None):
    """h_c = max over c's ball of MLP([(p - c) / r, f_p]), on the (centre, point) pairs: (B, M, C).
    pairs: the balls as ball_pairs gives them, if known (rigid_copies)."""
    b, m = centers.shape[:2]
    row, col = ball_pairs(xyz, centers, sa.radius, sa.s) if pairs is None else pairs
    pick = torch.index_select  # rows by a 1-D index: faster than x[idx], the same values
    local = (pick(xyz.reshape(-1, 3), 0, col) - pick(centers.reshape(-1, 3), 0, row)) / sa.radius  # (P, 3), radii
    if feat is not None:
        local = torch.cat([local, pick(feat.reshape(-1, feat.shape[-1]), 0, col)], -1)
    h = sa.mlp(local)  # (P, C), >= 0 after the last ReLU
    out = h.new_zeros(b * m, h.shape[1]).scatter_reduce(0, row[:, None].expand_as(h), h, "amax")
    return out.view(b, m, -1)


class PointNet2(nn.Module):
    """Two SA layers and a global SA layer: (B, N, 3) [+ (B, N, C)] -> (B, out)."""

    def __init__(self, c_in=0, out=128, m=(32, 8), radius=(0.04, 0.1), s=16, widths=((32, 64), (64, 128))):
        super().__init__()
        self.sa1 = SetAbstraction(m[0], radius[0], s, c_in, widths[0])
        self.sa2 = SetAbstraction(m[1], radius[1], s, widths[0][-1], widths[1])
        self.sa3 = mlp([widths[1][-1] + 3, 128, out])

    def forward(self, xyz, feat=None):
        c1, f1 = self.sa1(xyz, feat)
        c2, f2 = self.sa2(c1, f1)
        return self.pool(c2, f2)

    def pool(self, c2, f2):
        """The global layer: max over the second layer's centres of MLP([c / r_2, h_c])."""
        return self.sa3(torch.cat([c2 / self.sa2.radius, f2], -1)).amax(1)


# ------------------------------------------------------------------ many rigid copies of one cloud
def structure(net: PointNet2, x0: torch.Tensor) -> tuple:
    """What a rigid motion of the cloud x0 (N, 3) keeps: each SA layer's FPS indices and ball pairs
    (both depend only on distances between points). For rigid_copies; computed once a cloud."""
    out, xyz = [], x0[None]
    for sa in (net.sa1, net.sa2):
        idx = farthest_point_sample(xyz, sa.m)[0]  # (M,)
        centers = xyz[:, idx]
        out.append((idx, ball_pairs(xyz, centers, sa.radius, sa.s)))
        xyz = centers
    return tuple(out)


def rigid_copies_of(query: torch.Tensor, moved: torch.Tensor) -> bool:
    """Whether every row of moved (B, N, 3) is a rigid copy of query (N, 3): each point as far from
    the first point as in query (to 0.1 mm): what rigid_copies needs, checked cheaply (a test, not a proof)."""
    if moved.shape[1:] != query.shape:
        return False
    d0, d = (query - query[:1]).norm(dim=-1), (moved - moved[:, :1]).norm(dim=-1)
    return bool(((d - d0).abs() < 1e-4).all())


def rigid_copies(net: PointNet2, xyz: torch.Tensor, shared: tuple) -> tuple:
    """The second layer's centres and features (B, M2, 3), (B, M2, C) of B rigid copies (B, N, 3) of
    one cloud, from its structure(): the result of net.sa1 and net.sa2 on xyz, without running FPS
    and the ball query on every copy (a point on a ball's rim may fall either side in rounding).
    net.pool(*rigid_copies(...)) is net(xyz) (tests/test_pointnet.py)."""
    b, feat = xyz.shape[0], None
    for sa, (idx, (row, col)) in zip((net.sa1, net.sa2), shared):
        n, m = xyz.shape[1], len(idx)
        k = torch.arange(b).repeat_interleave(len(row))  # copy of each pair
        pairs = (row.repeat(b) + k * m, col.repeat(b) + k * n)
        centers = xyz[:, idx]
        feat = group_and_pool(sa, xyz, feat, centers, pairs)
        xyz = centers
    return xyz, feat


# ------------------------------------------------------------------ the naive reference (benchmark only)
def naive_group_and_pool(sa, xyz, feat, centers):
    """The common public formulation: the padded (B, M, S) neighbourhoods, all of them through the MLP."""
    nbr = naive_ball_query(xyz, centers, sa.radius, sa.s)  # (B, M, S)
    local = (gather(xyz, nbr) - centers.unsqueeze(2)) / sa.radius
    if feat is not None:
        local = torch.cat([local, gather(feat, nbr)], -1)
    return sa.mlp(local).amax(2)


def naive_farthest_point_sample(xyz, m):
    """The common public formulation: a Python loop over the batch and over the samples."""
    out = []
    for x in xyz:
        start = int(((x - x.mean(0)) ** 2).sum(-1).argmax())
        chosen, dist = [start], ((x - x[start]) ** 2).sum(-1)
        for _ in range(m - 1):
            nxt = int(dist.argmax())
            chosen.append(nxt)
            dist = torch.minimum(dist, ((x - x[nxt]) ** 2).sum(-1))
        out.append(torch.tensor(chosen))
    return torch.stack(out)


def naive_ball_query(xyz, centers, radius, s):
    """Full squared-distance matrix, then a full sort of every row."""
    d2 = ((centers.unsqueeze(2) - xyz.unsqueeze(1)) ** 2).sum(-1)
    d2, idx = d2.sort(dim=-1)
    d2, idx = d2[..., :s], idx[..., :s]
    first = idx[..., :1].expand_as(idx)
    return torch.where(d2 <= radius * radius, idx, first)
