"""The tiny PointNet++ (models/pointnet.py): shapes, sampling, neighbourhoods."""

import os

import numpy as np
import torch

from toolkit.models import Discriminator, RelationPrior, mdn_log_prob, mdn_sample, pointnet
from toolkit.models.pointnet import PointNet2, ball_pairs, ball_query, farthest_point_sample

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_shapes_and_permutation_invariance():
    torch.manual_seed(0)
    x = torch.rand(3, 128, 3) * 0.1
    net = PointNet2(out=64).eval()
    h = net(x)
    assert h.shape == (3, 64)
    perm = torch.randperm(128)
    assert torch.allclose(net(x[:, perm]), h, atol=1e-5)
    disc = Discriminator().eval()
    assert disc(x, torch.rand(3, 384, 3)).shape == (3,)
    rel = RelationPrior().eval()
    assert rel.relations(x, x).shape == (3, 10)
    la, mu, ls = rel.prior(x, x, torch.rand(3, 384, 3), torch.zeros(3, 10))
    assert la.shape == (3, 6) and mu.shape == (3, 6, 4) and ls.shape == (3, 6, 4)
    d = mdn_sample(la[0], mu[0], ls[0], 50)
    assert d.shape == (50, 4) and torch.all(d[:, 3].abs() <= np.pi)
    assert torch.isfinite(
        mdn_log_prob(la[:1].expand(50, -1), mu[:1].expand(50, -1, -1), ls[:1].expand(50, -1, -1), d)
    ).all()


def test_fps_distinct_and_spread_wider_than_random():
    g = torch.Generator().manual_seed(1)
    x = torch.rand(1, 500, 3, generator=g)
    idx = farthest_point_sample(x, 32)[0]
    assert len(set(idx.tolist())) == 32
    batch = torch.rand(4, 300, 3, generator=g)  # the same points as the naive loop picks
    assert torch.equal(farthest_point_sample(batch, 24), pointnet.naive_farthest_point_sample(batch, 24))

    def spacing(p):
        return (torch.cdist(p, p) + 10 * torch.eye(len(p))).min()

    rand = x[0, torch.randperm(500, generator=g)[:32]]
    assert spacing(x[0, idx]) > spacing(rand)
    nbr = ball_query(x, x[:, idx], 0.2, 8)[0]
    d = (x[0, nbr] - x[0, idx].unsqueeze(1)).norm(dim=-1)
    assert torch.all(d <= 0.2 + 1e-6)


def test_sparse_neighbourhoods_match_the_padded_ones():
    """ball_pairs holds the same neighbours as ball_query's padded rows (crowded and sparse balls),
    and the pair-list pooling gives the naive reference's features, gradients included."""
    g = torch.Generator().manual_seed(2)
    x = torch.cat([torch.randn(2, 100, 3, generator=g) * 0.02, torch.rand(2, 200, 3, generator=g) - 0.5], 1)
    centres = x[:, farthest_point_sample(x, 24)[0]]
    padded = ball_query(x, centres, 0.05, 8)
    row, col = ball_pairs(x, centres, 0.05, 8)
    counts = torch.bincount(row, minlength=48)
    assert counts.max() == 8 and counts.min() >= 1  # some balls crowded, every centre in its own
    for r in range(48):
        b, c = divmod(r, 24)
        assert set((col[row == r] - b * 300).tolist()) == set(padded[b, c].tolist())
    net = PointNet2(c_in=1, out=32)
    flag = torch.rand(2, 300, 1, generator=g)
    fast = net(x, flag)
    fast.sum().backward()
    grad = net.sa1.mlp[0].weight.grad.clone()
    net.zero_grad()
    orig = pointnet.group_and_pool
    pointnet.group_and_pool = pointnet.naive_group_and_pool
    try:
        ref = net(x, flag)
        ref.sum().backward()
    finally:
        pointnet.group_and_pool = orig
    assert torch.allclose(fast, ref, atol=1e-6)
    assert torch.allclose(net.sa1.mlp[0].weight.grad, grad, atol=1e-5)


def _turned(x0, yaw, shift):
    """Rigid copies of x0 (N, 3): turned by each yaw about z, then shifted: (B, N, 3)."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    R = torch.stack(
        [
            torch.stack([c, -s, 0 * c], -1),
            torch.stack([s, c, 0 * c], -1),
            torch.tensor([0.0, 0, 1]).expand(len(yaw), 3),
        ],
        1,
    )
    return x0 @ R.transpose(1, 2) + shift[:, None]


def test_rigid_copies_share_one_cloud_s_structure_and_give_the_encoder_s_output():
    """The fast path for the placed query (pointnet.rigid_copies): FPS and the balls found once on the
    cloud give what the encoder gives on each copy, row for row; a cloud that is not a rigid copy
    (stretched) gives something else, so the test can tell."""
    g = torch.Generator().manual_seed(3)
    x0 = torch.randn(128, 3, generator=g) * torch.tensor([0.03, 0.04, 0.05])
    copies = _turned(x0, torch.rand(40, generator=g) * 6.28 - 3.14, torch.randn(40, 3, generator=g) * 0.2)
    net = RelationPrior().eval().e
    with torch.no_grad():
        plain = net(copies)
        shared = pointnet.structure(net, x0)
        fast = net.pool(*pointnet.rigid_copies(net, copies, shared))
        stretched = net.pool(*pointnet.rigid_copies(net, copies * torch.tensor([2.0, 1, 1]), shared))
    assert fast.shape == plain.shape == (40, 128)
    assert torch.allclose(fast, plain, atol=1e-5)
    assert (fast == plain).all(1).float().mean() > 0.9  # a point on a ball's rim may fall either side
    assert not torch.allclose(stretched, net(copies * torch.tensor([2.0, 1, 1])), atol=1e-3)


def test_the_planner_s_predicates_are_p_rho_s_plain_call():
    """parts.LearnedPredicates (the rigid-copies path) against RelationPrior.relations on the same
    placed clouds of a real task."""
    from toolkit.models import load_models
    from toolkit.planning import Problem, parts
    from toolkit.planning.planner import make_context, prior_sample
    from toolkit.world.tasks import make_task
    from toolkit.world.transform import place

    rel, disc = load_models()
    full = parts.preset("full_lf100", rel, disc)
    ctx = make_context(Problem.of(make_task(4)), seed=0)
    moved = place(ctx.query, ctx.o_j, prior_sample(ctx, full.sampler, 60))
    with torch.no_grad():
        plain = torch.sigmoid(rel.relations(moved - ctx.o_j, (ctx.anchor - ctx.o_j)[None]))
    assert torch.allclose(full.predicates(ctx, moved), plain, atol=1e-5)
    assert pointnet.rigid_copies_of(ctx.query, moved)
    stretched = moved * torch.tensor([1.5, 1.0, 1.0])  # not rigid copies: the plain encoder's answer
    assert not pointnet.rigid_copies_of(ctx.query, stretched)
    with torch.no_grad():
        plain = torch.sigmoid(rel.relations(stretched - ctx.o_j, (ctx.anchor - ctx.o_j)[None]))
    assert torch.allclose(full.predicates(ctx, stretched), plain, atol=1e-6)
