"""The learned models of section 2.1, on top of the tiny PointNet++.

  e(x) -> h                       object encoder (shared by p_rho and pi)
  e_Z(x_Z) -> h_Z                 scene encoder, points within r of the anchor centroid o_j
  p_rho(x_i, x_j) -> rho_hat      relation predictor, 10 sigmoid outputs (from e(x_i), e(x_j) and the clouds' geometry)
  pi(x_i, x_j, Z, rho) -> GMM     MDN pose prior over delta = (dx, dy, dz, dyaw)
  f(x_i (+) delta, Z') -> [0, 1]  scene discriminator on the region around the new centroid

Clouds go in as torch float tensors (B, N, 3) already expressed in the frames
below; `prepare_*` functions build those inputs from world-frame clouds.
"""

import math

import torch
from torch import nn
from torch.nn import functional as F

from .. import config as C
from .pointnet import PointNet2, mlp

EMBED = 128  # our choice: embedding size of e(x)
GAP_CAP = 4.0  # our choice: p_rho's gap inputs are capped at 4 units: 20 cm coarse (NEAR_DIST) ...
FINE_GAP = 0.005  # ... and 2 cm fine (in units of 5 mm, where touching is decided)
CLOSE_RADII = (0.005, 0.01, 0.02)  # our choice: shares of each cloud's points this close to the other cloud
BOX_CAP, OFFSET_CAP = 4.0, 8.0  # our choice: box separations and the centroid offset (NEAR_DIST units) capped
PAIR_FEATURES = 20  # the length of pair_features
MDN_K = 6  # our choice: number of mixture components


def head(sizes):
    return nn.Sequential(mlp(sizes[:-1], norm=True), nn.Linear(sizes[-2], sizes[-1]))


# ------------------------------------------------------------------ input frames
def resample(x: torch.Tensor, n: int, gen: torch.Generator | None = None) -> torch.Tensor:
    """(N, 3) -> (n, 3): a random subset (or with repeats when N < n)."""
    m = x.shape[0]
    idx = torch.randperm(m, generator=gen)[:n] if m >= n else torch.randint(m, (n,), generator=gen)
    return x[idx]


def sq_dists(centers, scene):
    """(B, 3), (S, 3) -> (B, S) squared distances."""
    return torch.cdist(centers.unsqueeze(0), scene.unsqueeze(0))[0].pow_(2)


def local_region(scene, centers, n, gen=None, hidden=None, d2=None, draws=None):
    """(S, 3) scene points, (B, 3) centres -> (B, n, 3) random points within SCENE_RADIUS of each centre,
    expressed relative to the centre (points outside the ball are replaced by the centre itself).
    hidden: (B, S) bool, points left out for that centre (occlusion.hidden_by); d2: sq_dists, if known;
    draws: the (B, S) uniform draws that choose the points, if drawn already (else from gen)."""
    d2 = sq_dists(centers, scene) if d2 is None else d2
    inside = d2 <= C.SCENE_RADIUS**2
    if hidden is not None:
        inside &= ~hidden
    draws = torch.rand(d2.shape, generator=gen) if draws is None else draws
    key = draws + (~inside) * 2.0
    idx = key.topk(min(n, scene.shape[0]), dim=1, largest=False).indices
    pts = scene[idx] - centers.unsqueeze(1)
    ok = torch.gather(inside, 1, idx).unsqueeze(-1)
    pts = torch.where(ok, pts, torch.zeros_like(pts))
    if pts.shape[1] < n:
        pts = torch.cat([pts, pts[:, : n - pts.shape[1]]], 1)
    return pts


def contact_region(scene, centers, n=C.SCENE_POINTS_MODEL, gen=None, hidden=None, draws=None):
    """The discriminator's view of Z': half of the n points are the scene points nearest the
    candidate centroid (where contact happens), half random within SCENE_RADIUS; relative to the centre.
    hidden: (B, S) bool, points left out for that centre (occlusion.hidden_by); draws: local_region's."""
    near = n // 2
    d2 = sq_dists(centers, scene)
    seen = d2 if hidden is None else d2.masked_fill(hidden, float("inf"))
    idx_near = seen.topk(min(near, scene.shape[0]), dim=1, largest=False).indices
    pts = scene[idx_near] - centers.unsqueeze(1)
    if pts.shape[1] < near:
        pts = torch.cat([pts, pts[:, : near - pts.shape[1]]], 1)
    return torch.cat([pts, local_region(scene, centers, n - near, gen, hidden, d2, draws)], 1)


# ------------------------------------------------------------------ relation predictor and prior (trained jointly)
def pair_features(xi, xj):
    """(B, PAIR_FEATURES): what p_rho sees of the two clouds' geometry beside their embeddings (our
    addition; the paper feeds it the two embeddings only, and two global embeddings resolve a gap
    of millimetres poorly). xi (B, N, 3), xj (B or 1, N, 3), both in the anchor frame. In order:
    the closest distance coarse (NEAR_DIST units) and fine (FINE_GAP units), the share of x_i's
    points within each CLOSE_RADII of x_j, the box separations lo_i - hi_j and lo_j - hi_i, the
    centroid offset, the share of x_j's points close to x_i, and the direction of the closest pair."""
    xj = xj.expand(xi.shape[0], -1, -1)
    d = torch.cdist(xi, xj)  # (B, Ni, Nj)
    gap = d.flatten(1).min(1)
    near_i, near_j = d.amin(2), d.amin(1)
    share_i = torch.stack([(near_i < r).float().mean(1) for r in CLOSE_RADII], 1)
    share_j = torch.stack([(near_j < r).float().mean(1) for r in CLOSE_RADII], 1)
    rows = torch.arange(len(xi))
    a, b = gap.indices // d.shape[2], gap.indices % d.shape[2]
    closest = xi[rows, a] - xj[rows, b]
    closest = closest / (closest.norm(dim=1, keepdim=True) + 1e-6)
    lo_i, hi_i, lo_j, hi_j = xi.amin(1), xi.amax(1), xj.amin(1), xj.amax(1)
    n = C.NEAR_DIST
    return torch.cat([
        (gap.values / n).clamp(max=GAP_CAP).unsqueeze(-1), (gap.values / FINE_GAP).clamp(max=GAP_CAP).unsqueeze(-1),
        share_i, ((lo_i - hi_j) / n).clamp(-BOX_CAP, BOX_CAP), ((lo_j - hi_i) / n).clamp(-BOX_CAP, BOX_CAP),
        ((xi.mean(1) - xj.mean(1)) / n).clamp(-OFFSET_CAP, OFFSET_CAP) / 2, share_j, closest,
    ], 1)  # fmt: skip


CONVERSE = [C.PREDICATES.index(p) for p in C.CONVERSE]  # column k of (j, i) answers predicate k of (i, j)


class RelationPrior(nn.Module):
    """e, e_Z, p_rho and pi of the paper, trained jointly (BCE + MDN negative log-likelihood)."""

    def __init__(self, embed=EMBED, k=MDN_K, n_pred=len(C.PREDICATES)):
        super().__init__()
        self.k = k
        self.e = PointNet2(out=embed)
        self.e_z = PointNet2(out=embed, m=(48, 12), radius=(0.08, 0.2))
        self.p_rho = head([2 * embed + PAIR_FEATURES, 256, 128, n_pred])  # + the clouds' geometry
        self.pi = head([3 * embed + n_pred, 256, 256, k * 9])

    def relations(self, xi, xj, hj=None):
        """Predicate logits. xi, xj: (B, N, 3) in the anchor frame (minus o_j). hj: cached e(xj)."""
        hj = self.e(xj) if hj is None else hj
        return self.relations_from_embeddings(self.e(xi), hj.expand(xi.shape[0], -1), xi, xj)

    @torch.no_grad()
    def seen_relations(self, pairs, gen=None, draws=C.RELATION_DRAWS):
        """Predicate probabilities (P, 10) of seen pairs: `pairs` is a list of two whole clouds (x_i,
        x_j), (N, 3) tensors of any size in the world frame. Each pair is scored on `draws` random
        subsamples of the two clouds in each of its two orders, (x_i, x_j) and (x_j, x_i) with the
        converse predicates read back (left_of of (i, j) is right_of of (j, i)); the mean is returned."""
        xi, xj = [], []
        for a, b in pairs:
            oa, ob = a.mean(0), b.mean(0)
            for _ in range(draws):  # each order on subsamples of its own, in its own anchor's frame
                xi += [resample(a, C.OBJ_POINTS, gen) - ob, resample(b, C.OBJ_POINTS, gen) - oa]
                xj += [resample(b, C.OBJ_POINTS, gen) - ob, resample(a, C.OBJ_POINTS, gen) - oa]
        p = torch.sigmoid(self.relations(torch.stack(xi), torch.stack(xj))).view(len(pairs), draws, 2, -1)
        return ((p[:, :, 0] + p[:, :, 1][..., CONVERSE]) / 2).mean(1)

    def relations_from_embeddings(self, hi, hj, xi, xj):
        """Predicate logits from e(x_i), e(x_j) (B, EMBED) and the clouds themselves (pair_features)."""
        return self.p_rho(torch.cat([hi, hj, pair_features(xi, xj)], -1))

    def prior(self, xi_own, xj, xz, rho, hj=None):
        """MDN parameters (log alpha (B,K), mu (B,K,4), log sigma (B,K,4)).
        xi_own: query minus its own centroid; xj, xz: anchor and scene region minus o_j; rho: (B, 10)."""
        hj = self.e(xj) if hj is None else hj
        return self.prior_from_embeddings(self.e(xi_own), hj, self.e_z(xz), rho)

    def prior_from_embeddings(self, hi_own, hj, hz, rho):
        out = self.pi(torch.cat([hi_own, hj, hz, rho], -1)).view(-1, self.k, 9)
        log_alpha = F.log_softmax(out[..., 0], -1)
        mu = out[..., 1:5] * 0.1  # offsets in decimetres: keeps early outputs small
        mu = torch.cat([mu[..., :3], out[..., 4:5]], -1)
        log_sigma = out[..., 5:9].clamp(-6, 1)
        return log_alpha, mu, log_sigma


def mdn_log_prob(
    log_alpha: torch.Tensor, mu: torch.Tensor, log_sigma: torch.Tensor, delta: torch.Tensor
) -> torch.Tensor:
    """log pi(delta) of a diagonal GMM; the yaw residual is wrapped to (-pi, pi]."""
    r = delta.unsqueeze(1) - mu
    r = torch.cat([r[..., :3], torch.atan2(torch.sin(r[..., 3:]), torch.cos(r[..., 3:]))], -1)
    comp = -0.5 * ((r / log_sigma.exp()) ** 2).sum(-1) - log_sigma.sum(-1) - 2 * math.log(2 * math.pi)
    return torch.logsumexp(log_alpha + comp, -1)


def mdn_sample(
    log_alpha: torch.Tensor, mu: torch.Tensor, log_sigma: torch.Tensor, n: int, gen: torch.Generator | None = None
) -> torch.Tensor:
    """n samples of delta from the GMM of a single example (log_alpha (K,), mu (K,4), log_sigma (K,4))."""
    comp = torch.multinomial(log_alpha.exp(), n, replacement=True, generator=gen)
    eps = torch.randn(n, 4, generator=gen)
    d = mu[comp] + eps * log_sigma[comp].exp()
    d[:, 3] = torch.atan2(torch.sin(d[:, 3]), torch.cos(d[:, 3]))
    return d


# ------------------------------------------------------------------ scene discriminator
class Discriminator(nn.Module):
    """f(x_i (+) delta, Z'): one PointNet++ over the region around the candidate centroid,
    with a per-point flag marking the query's points.  Returns logits; sigmoid gives realism."""

    def __init__(self):
        super().__init__()
        self.net = PointNet2(c_in=1, out=256, m=(48, 12), radius=(0.06, 0.2))
        self.out = head([256, 128, 1])

    def forward(self, query, region):
        """query: (B, Nq, 3), region: (B, Ns, 3), both relative to the candidate centroid."""
        return self.out(self.embed(query, region)).squeeze(-1)

    def embed(self, query, region):
        xyz = torch.cat([query, region], 1)
        flag = torch.cat([torch.ones_like(query[..., :1]), torch.zeros_like(region[..., :1])], 1)
        return self.net(xyz, flag)

    def rows(self, query, region, keep):
        """forward's logits (B,) for the rows `keep` (B,) bool of a batch, given only those rows'
        inputs: the PointNet++ runs on them alone, the head on all B rows (zeros elsewhere; its
        values there mean nothing), as the head's products round alike only at the same batch size."""
        h = self.embed(query, region)
        whole = h.new_zeros(len(keep), h.shape[1])
        whole[keep] = h
        return self.out(whole).squeeze(-1)
