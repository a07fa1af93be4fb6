"""The planner's swappable parts (design.md) and Table 1's presets.

pose samplers   MDNSampler (the prior pi), MeanSampler (its component means only), UniformSampler
realism scorers DiscriminatorScore (f), NoRealism (lambda_f = 0, no Eq. 3), MDNDensityScore (pi as the score)
predicate       LearnedPredicates (p_rho), RulePredicates (the point-cloud rule baseline)
Each part is a small class; pass any object with the same method to swap one.
"""
from dataclasses import dataclass

import numpy as np
import torch

from . import config as C
from . import predicates as P
from .models import contact_region, local_region, mdn_log_prob, mdn_sample
from .occlusion import hidden_by


@dataclass
class Context:
    """What the parts see of a planning problem (tensors, world frame)."""
    query: torch.Tensor        # (Nq, 3) the query's cloud x_i (OBJ_POINTS)
    anchor: torch.Tensor       # (Na, 3) the anchor's cloud x_j
    o_j: torch.Tensor          # (3,) anchor centroid
    scene_rest: torch.Tensor   # (S, 3) Z without the query's points
    goal: torch.Tensor         # (10,) desired predicates (1 = must hold)
    goal_idx: torch.Tensor     # indices of the goal predicates
    gen: torch.Generator
    reach: float | None = None # placements must lie this close (xy) to the robot's base (None: anywhere)
    support: object = None     # a support.SeenScene: placements must be held up by, and clear of, the seen scene
    footprint: tuple = None    # (inner, ring) support.footprint() of the query's whole cloud, where it stands now
    camera: object = None      # sensing.Camera: what the placed query would hide from it (occlusion.py)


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
        if not hasattr(ctx, "_mix"):
            ctx._mix = self.mixture(ctx)
        return mdn_sample(*ctx._mix, n, ctx.gen)


class MeanSampler(MDNSampler):
    """Samples only the MDN's component means (chosen by their weights): a learned policy, no noise."""

    def sample(self, ctx, n):
        if not hasattr(ctx, "_mix"):
            ctx._mix = self.mixture(ctx)
        la, mu, _ = ctx._mix
        return mu[torch.multinomial(la.exp(), n, replacement=True, generator=ctx.gen)].clone()


class UniformSampler:
    """Uniform over a box around the anchor (our choice: +-35 cm, +-15 cm in height, any yaw)."""

    def sample(self, ctx, n):
        u = torch.rand(n, 4, generator=ctx.gen) * 2 - 1
        return u * torch.tensor([0.35, 0.35, 0.15, np.pi])


# ------------------------------------------------------------------ realism
class DiscriminatorScore:
    """f on the region around each placed query. hide (ours): the region leaves out the scene
    points the placed query would hide from the camera (occlusion.py); hide=False gives Eq. 2's
    T as the paper writes it, the scene exactly as it was seen; None (default) follows
    config.HIDE_OCCLUDED (`--no-hide` on the command line)."""

    def __init__(self, model, hide=None):
        self.model, self.hide = model, hide

    def __call__(self, ctx, moved, delta):
        hide = C.HIDE_OCCLUDED if self.hide is None else self.hide
        with torch.no_grad():
            c = moved.mean(1)
            hidden = hidden_by(ctx.camera, moved, ctx.scene_rest) if hide and ctx.camera is not None else None
            region = contact_region(ctx.scene_rest, c, C.SCENE_POINTS_MODEL, ctx.gen, hidden)
            return torch.sigmoid(self.model(moved - c.unsqueeze(1), region))


class NoRealism:
    """lambda_f = 0 and no realism constraint: every pose counts as realistic."""
    disabled = True

    def __call__(self, ctx, moved, delta):
        return torch.ones(len(delta))


class MDNDensityScore(MDNSampler):
    """The prior's density as the realism score: pi(delta) / max_k pi(mu_k), in (0, 1]."""

    def __call__(self, ctx, moved, delta):
        if not hasattr(ctx, "_mix"):
            ctx._mix = self.mixture(ctx)
        la, mu, ls = ctx._mix
        lp = mdn_log_prob(la[None], mu[None], ls[None], delta)
        ref = mdn_log_prob(la[None], mu[None], ls[None], mu).max()
        return (lp - ref).clamp(max=0).exp()


# ------------------------------------------------------------------ predicates
class LearnedPredicates:
    def __init__(self, model):
        self.model = model

    def __call__(self, ctx, moved):
        with torch.no_grad():
            xj = (ctx.anchor - ctx.o_j)[None]
            hj = self.model.e(xj)
            return torch.sigmoid(self.model.relations(moved - ctx.o_j, xj, hj))


class RulePredicates:
    def __call__(self, ctx, moved):
        anchor = ctx.anchor.numpy()
        out = [P.baseline({1: m.numpy(), 2: anchor}, [(1, 2)])[0] for m in moved]
        return torch.tensor(np.array(out), dtype=torch.float32)


# ------------------------------------------------------------------ Table 1 presets
@dataclass
class Preset:
    name: str
    sampler: object
    realism: object
    predicates: object
    lambda_f: float
    lambda_rho: float = C.LAMBDA_RHO


PRESETS = ("full_lf100", "full_lf1", "no_discriminator", "mean_only", "mdn_prior")
EXTRA_PRESETS = ("uniform", "uniform_no_discriminator", "rules")   # ours, beyond the paper's rows
PAPER_T1 = {"full_lf100": (93, 87, 84, 71), "full_lf1": (94, 81, 78, 67), "no_discriminator": (100, 3, 3, 25),
            "mean_only": (96, 27, 27, 39), "mdn_prior": (99, 6, 6, 42)}


def preset(name, relation_model, discriminator):
    rel = LearnedPredicates(relation_model)
    if name == "full_lf100":
        return Preset(name, MDNSampler(relation_model), DiscriminatorScore(discriminator), rel, 100.0)
    if name == "full_lf1":
        return Preset(name, MDNSampler(relation_model), DiscriminatorScore(discriminator), rel, 1.0)
    if name == "no_discriminator":
        return Preset(name, MDNSampler(relation_model), NoRealism(), rel, 0.0)
    if name == "mean_only":
        return Preset(name, MeanSampler(relation_model), NoRealism(), rel, 0.0)
    if name == "mdn_prior":
        return Preset(name, MDNSampler(relation_model), MDNDensityScore(relation_model), rel, 1.0)
    if name == "uniform":            # ours: no prior, the discriminator alone judges realism
        return Preset(name, UniformSampler(), DiscriminatorScore(discriminator), rel, 100.0)
    if name == "uniform_no_discriminator":   # ours: neither prior nor discriminator
        return Preset(name, UniformSampler(), NoRealism(), rel, 0.0)
    if name == "rules":
        return Preset(name, MDNSampler(relation_model), DiscriminatorScore(discriminator), RulePredicates(), 100.0)
    raise ValueError(f"unknown preset {name!r}; choose from {', '.join(PRESETS + EXTRA_PRESETS)}")
