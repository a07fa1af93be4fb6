"""The planner's swappable parts and Table 1's presets.

pose samplers   MDNSampler (the prior pi), MeanSampler (its component means only), UniformSampler
realism scorers DiscriminatorScore (f), NoRealism (lambda_f = 0, no Eq. 3), MDNDensityScore (pi as the score)
predicate       LearnedPredicates (p_rho), RulePredicates (the point-cloud rule baseline)
Each part is a small class; pass any object with the same method to swap one.
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import torch

from .. import config as C
from ..models import pointnet
from ..models.networks import contact_region, local_region, mdn_log_prob, mdn_sample
from ..world import predicates as P
from ..world.occlusion import hidden_by
from .settings import PlannerSettings, check_preset

UNIFORM_BOX = (0.35, 0.35, 0.15, np.pi)  # our choice: the uniform sampler's box around the anchor (m, m, m, rad)


@dataclass
class Context:
    """What the parts see of a planning problem (tensors, world frame)."""

    query: torch.Tensor  # (Nq, 3) the query's cloud x_i (OBJ_POINTS)
    anchor: torch.Tensor  # (Na, 3) the anchor's cloud x_j
    o_j: torch.Tensor  # (3,) anchor centroid
    scene_rest: torch.Tensor  # (S, 3) Z without the query's points
    goal: torch.Tensor  # (10,) desired predicates (1 = must hold)
    goal_idx: torch.Tensor  # indices of the goal predicates
    gen: torch.Generator
    reach: float | None = None  # placements must lie this close (xy) to the robot's base (None: anywhere)
    seen: object = None  # a seen_scene.SeenScene: placements must be held up by, and clear of, the seen scene
    footprint: tuple = None  # (inner, ring) seen_scene.footprint() of the query's whole cloud, where it stands now
    camera: object = None  # sensing.Camera: what the placed query would hide from it (world.occlusion)
    more: list = field(default_factory=list)  # one Context per further (goal, anchor) term (planner.make_context)
    memo: dict = field(default_factory=dict)  # what a part computes once a context, keyed by (what, its model)

    def once(self, what: str, model, make):
        """make(), computed once for this context and this model (a mixture, an anchor's embedding)."""
        key = (what, id(model))
        if key not in self.memo:
            self.memo[key] = (model, make())  # the model kept beside it: its id is never another's
        return self.memo[key][1]


# ------------------------------------------------------------------ samplers
class MDNSampler:
    def __init__(self, model):
        self.model = model

    def mixture(self, ctx):
        m = self.model
        with torch.no_grad():
            xi_own = (ctx.query - ctx.query.mean(0))[None]
            xj = (ctx.anchor - ctx.o_j)[None]
            xz = local_region(ctx.scene_rest, ctx.o_j[None], C.SCENE_POINTS_MODEL, ctx.gen)
            la, mu, ls = m.prior(xi_own, xj, xz, ctx.goal[None])
        return la[0], mu[0], ls[0]

    def sample(self, ctx, n):
        return mdn_sample(*ctx.once("mixture", self.model, lambda: self.mixture(ctx)), n, ctx.gen)


class MeanSampler(MDNSampler):
    """Samples only the MDN's component means (chosen by their weights): a learned policy, no noise."""

    def sample(self, ctx, n):
        la, mu, _ = ctx.once("mixture", self.model, lambda: self.mixture(ctx))
        return mu[torch.multinomial(la.exp(), n, replacement=True, generator=ctx.gen)].clone()


class UniformSampler:
    """Uniform over a box around the anchor (UNIFORM_BOX: +-35 cm, +-15 cm in height, any yaw)."""

    def sample(self, ctx, n):
        u = torch.rand(n, 4, generator=ctx.gen) * 2 - 1
        return u * torch.tensor(UNIFORM_BOX)


# ------------------------------------------------------------------ realism
class Realism:
    """A realism scorer's interface: __call__(ctx, moved, delta) -> (B,) f in [0, 1]; rows(ctx, moved,
    delta, keep) -> f of the rows `keep`, NaN elsewhere (by default the whole batch's call, masked);
    uses_realism: whether Eq. 3's threshold applies (False: every pose counts as realistic)."""

    uses_realism = True

    def rows(self, ctx, moved, delta, keep):
        return torch.where(keep, self(ctx, moved, delta), torch.tensor(float("nan")))


class DiscriminatorScore(Realism):
    """f on the region around each placed query. hide (ours, the default): the region leaves out the
    scene points the placed query would hide from the camera (world.occlusion); hide=False gives
    Eq. 2's T as the paper writes it, the scene exactly as it was seen (`--no-hide`)."""

    def __init__(self, model, hide=True):
        self.model, self.hide = model, hide

    def __call__(self, ctx, moved, delta):
        return self.rows(ctx, moved, delta, torch.ones(len(moved), dtype=torch.bool))

    def rows(self, ctx, moved, delta, keep):
        """f of the rows `keep` (B,) bool, NaN elsewhere, each bit for bit as the whole batch's call
        gives it: the region's random draws are made for the whole batch, the network scores the
        kept rows (Discriminator.rows)."""
        with torch.no_grad():
            draws = torch.rand(len(moved), len(ctx.scene_rest), generator=ctx.gen)[keep]
            if not keep.any():
                return torch.full((len(keep),), float("nan"))
            moved = moved[keep]
            c = moved.mean(1)
            hidden = hidden_by(ctx.camera, moved, ctx.scene_rest) if self.hide and ctx.camera is not None else None
            region = contact_region(ctx.scene_rest, c, C.SCENE_POINTS_MODEL, hidden=hidden, draws=draws)
            f = torch.sigmoid(self.model.rows(moved - c.unsqueeze(1), region, keep))  # over all B: a
            return f.masked_fill_(~keep, float("nan"))  # vector's tail may round its last bit apart


class NoRealism(Realism):
    """lambda_f = 0 and no realism constraint: every pose counts as realistic."""

    uses_realism = False

    def __call__(self, ctx, moved, delta):
        return torch.ones(len(delta))


class MDNDensityScore(MDNSampler, Realism):
    """The prior's density as the realism score: pi(delta) / max_k pi(mu_k), in (0, 1]."""

    def __call__(self, ctx, moved, delta):
        la, mu, ls = ctx.once("mixture", self.model, lambda: self.mixture(ctx))
        lp = mdn_log_prob(la[None], mu[None], ls[None], delta)
        ref = mdn_log_prob(la[None], mu[None], ls[None], mu).max()
        return (lp - ref).clamp(max=0).exp()


# ------------------------------------------------------------------ predicates
class LearnedPredicates:
    """p_rho of the placed query. moved (B, N, 3) is x_i (+) delta for each delta (planner.score):
    rigid copies of ctx.query, so e(x_i)'s FPS and ball query run once a context
    (pointnet.rigid_copies), as does e(x_j); other clouds take the plain encoder."""

    def __init__(self, model):
        self.model = model

    def __call__(self, ctx, moved):
        e = self.model.e
        with torch.no_grad():
            xi, xj = moved - ctx.o_j, (ctx.anchor - ctx.o_j)[None]
            hj, query = ctx.once(
                "anchor and query", self.model, lambda: (e(xj), pointnet.structure(e, ctx.query - ctx.o_j))
            )
            if not pointnet.rigid_copies_of(ctx.query, moved):
                return torch.sigmoid(self.model.relations(xi, xj, hj))
            hi = e.pool(*pointnet.rigid_copies(e, xi, query))
            return torch.sigmoid(self.model.relations_from_embeddings(hi, hj.expand(len(xi), -1), xi, xj))


class RulePredicates:
    def __call__(self, ctx, moved):
        anchor = ctx.anchor.numpy()
        out = [P.baseline({1: m.numpy(), 2: anchor}, [(1, 2)])[0] for m in moved]
        return torch.tensor(np.array(out), dtype=torch.float32)


# ------------------------------------------------------------------ Table 1 presets
@dataclass
class Preset:
    """The planner's parts and settings: a row of Table 1."""

    name: str
    sampler: object
    realism: object
    predicates: object
    settings: PlannerSettings = field(default_factory=PlannerSettings)
    refit: object = None  # line 17, the Gaussian of the elites: None for planner.fit_gaussian (an exercise's own)


def preset(
    name: str, relation_model, discriminator, hide: bool = True, settings: PlannerSettings | None = None
) -> Preset:
    """Table 1's row `name` with these models. hide: the discriminator's (DiscriminatorScore).
    settings: the planner's settings to start from (lambda_f is the preset's own)."""
    base = settings or PlannerSettings()
    rel, f = LearnedPredicates(relation_model), DiscriminatorScore(discriminator, hide)
    rows = {
        "full_lf100": (MDNSampler(relation_model), f, rel, 100.0),
        "full_lf1": (MDNSampler(relation_model), f, rel, 1.0),
        "no_discriminator": (MDNSampler(relation_model), NoRealism(), rel, 0.0),
        "mean_only": (MeanSampler(relation_model), NoRealism(), rel, 0.0),
        "mdn_prior": (MDNSampler(relation_model), MDNDensityScore(relation_model), rel, 1.0),
        "uniform": (UniformSampler(), f, rel, 100.0),  # ours: no prior, the discriminator alone judges realism
        "uniform_no_discriminator": (UniformSampler(), NoRealism(), rel, 0.0),  # ours: neither prior nor f
        "rules": (MDNSampler(relation_model), f, RulePredicates(), 100.0),  # ours: the rule baseline as p_rho
    }
    sampler, realism, predicates, lambda_f = rows[check_preset(name)]
    return Preset(name, sampler, realism, predicates, dataclasses.replace(base, lambda_f=lambda_f))
