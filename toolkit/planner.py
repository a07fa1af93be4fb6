"""Algorithm 1: placement planning by CEM with rejection sampling.

    minimise  c(delta) = lambda_f ||1 - f(x_i (+) delta, Z')|| + lambda_rho ||p_rho(x_i (+) delta, x_j) - rho_ij||   (Eq. 1)
    s.t.      Z' = T(Z, x_i (+) delta)        (Eq. 2, by construction)
              f > eps_f                        (Eq. 3)
              p_rho[rho_ij] > eps_rho          (Eq. 4)
              Pi(x_i (+) delta) = 1            (Eq. 5, the placed object is in the camera's view)

For pick and place (ours, not the paper's): Problem.reach keeps placements within the arm's
reach, and Problem.support asks that what the camera saw hold the placed object up (support.py).

Iteration 0 samples delta from the prior pi, later ones from the Gaussian N(mu', Sigma')
fitted to the previous iteration's N_elite lowest-cost feasible samples.  Every candidate
of a batch is scored in one batched call.  Every iteration is kept for the viewer.

f is scored on random subsamples of the query and of the scene region, so one score is noisy,
and the lowest cost of hundreds of noisy scores is biased toward lucky draws.  At the end the
N_elite best feasible candidates are therefore scored again in RESCORE_DRAWS fresh contexts
(new subsamples), and the best mean cost wins among those whose mean goal probability still
passes eps_rho (our choice; the paper keeps the lowest single cost).
"""
import time
from dataclasses import dataclass, field

import numpy as np
import torch

from . import config as C
from . import predicates as P
from . import support
from .models import resample
from .parts import Context
from .transform import place


@dataclass
class Problem:
    points: np.ndarray        # (N, 3) segmented scene cloud Z
    labels: np.ndarray        # (N,)
    query: int                # segment id of x_i
    anchor: int               # segment id of x_j
    goal: tuple               # predicate names that must hold, e.g. ("right_of",)
    camera: object            # sensing.Camera, for Pi
    reach: float | None = None  # if set, the placed centroid must lie this close (xy) to the robot's base
    support: bool = False       # if set, the placed cloud must be held up by, and clear of, the seen scene (support.py)


@dataclass
class Iteration:
    samples: np.ndarray       # (M, 4) every delta drawn this iteration
    feasible: np.ndarray      # (M,) bool: passed Eqs. 3-5
    realism: np.ndarray       # (M,) f
    goal_prob: np.ndarray     # (M,) min over goal predicates of p_rho
    cost: np.ndarray          # (M,) Eq. 1 (inf where infeasible)
    elites: np.ndarray        # indices into samples
    mean: np.ndarray          # (4,) fitted surrogate
    std: np.ndarray           # (4,)


@dataclass
class PlanResult:
    delta: np.ndarray | None  # best feasible delta, or None
    reason: str               # "ok", "no feasible sample", "time budget spent"
    cost: float
    realism: float
    goal_prob: float
    placed: np.ndarray | None # (Nq, 3) x_i (+) delta
    iterations: list = field(default_factory=list)
    seconds: float = 0.0
    o_j: np.ndarray = None
    query_centroid: np.ndarray = None
    rescored: np.ndarray = None   # (R, 4) the best candidates, in the order of their re-scored mean cost

    @property
    def found(self):
        return self.delta is not None

    def ranked(self, k=5):
        """Up to k feasible deltas: the re-scored candidates in order (the first is self.delta), then the
        other feasible ones, lowest cost first; execution falls back on them when the arm cannot reach the best."""
        if not self.found:
            return []
        first = [np.asarray(d) for d in (self.rescored if self.rescored is not None else [self.delta])]
        rows = [(c, tuple(d)) for it in self.iterations for d, c, ok in zip(it.samples, it.cost, it.feasible) if ok]
        rest = [np.array(d) for _, d in sorted(rows) if not any(np.allclose(d, x) for x in first)]
        return (first + rest)[:k]


def make_context(problem, seed=0, like=None):
    """The parts' view of a problem: subsampled clouds (seeded), the goal, and for the support check
    the seen scene and the query's footprint (taken from the context `like` if given: a plan builds
    them once)."""
    gen = torch.Generator().manual_seed(seed)
    pts = torch.as_tensor(problem.points, dtype=torch.float32)
    lab = torch.as_tensor(problem.labels)
    q, a = pts[lab == problem.query], pts[lab == problem.anchor]
    if len(q) < C.MIN_VISIBLE_POINTS or len(a) < C.MIN_VISIBLE_POINTS:
        raise ValueError(f"query {problem.query} or anchor {problem.anchor} is not visible in the cloud")
    for g in problem.goal:
        if g not in P.INDEX:
            raise ValueError(f"unknown predicate {g!r}; choose from {', '.join(P.PREDICATES)}")
    goal = torch.zeros(len(P.PREDICATES))
    idx = torch.tensor([P.INDEX[g] for g in problem.goal], dtype=torch.long)
    goal[idx] = 1
    rest = pts[lab != problem.query]
    rest = rest[torch.randperm(len(rest), generator=gen)[:C.SCENE_KEEP]]   # as many scene points as in training
    query, seen, foot = resample(q, C.OBJ_POINTS, gen), None, None
    if problem.support and like is not None:
        seen, foot = like.support, like.footprint
    elif problem.support:
        seen = support.SeenScene.from_cloud(problem.points, problem.labels, problem.query, problem.camera)
        foot = tuple(torch.as_tensor(f) for f in support.footprint(q.numpy()))
    return Context(query, resample(a, C.OBJ_POINTS, gen), a.mean(0), rest, goal, idx, gen,
                   problem.reach, seen, foot, problem.camera)


def placed_footprint(ctx, delta):
    """The query's footprint and the ring around it (ctx.footprint) moved by each delta, as
    x_i (+) delta moves the query: (B, F, 3), (B, R, 3)."""
    return tuple(place(f, ctx.o_j, delta, o_i=ctx.query.mean(0)) for f in ctx.footprint)


def score(ctx, parts, delta, camera):
    """Eqs. 1, 3-5 for a batch of deltas, in one batched call of each model."""
    moved = place(ctx.query, ctx.o_j, delta)                           # (B, N, 3)
    f = parts.realism(ctx, moved, delta)
    rho = parts.predicates(ctx, moved)                                 # (B, 10)
    goal_p = rho[:, ctx.goal_idx].min(1).values
    in_view = torch.as_tensor(camera.in_view(moved.reshape(-1, 3).numpy()).reshape(moved.shape[:2]).all(1))
    eps_f = -1.0 if getattr(parts.realism, "disabled", False) else C.EPS_F
    feasible = (f > eps_f) & (goal_p > C.EPS_RHO) & in_view
    if ctx.reach is not None:                                          # for execution: within the arm's reach
        feasible &= moved.mean(1)[:, :2].norm(dim=1) < ctx.reach
    if ctx.support is not None:                                        # ... and held up by what the camera saw
        feasible &= support.supported(ctx.support, *placed_footprint(ctx, delta))
    cost = parts.lambda_f * (1 - f).abs() + parts.lambda_rho * (rho[:, ctx.goal_idx] - 1).norm(dim=1)
    return moved, f, goal_p, feasible, cost


def fit_gaussian(elites):
    """Mean and std of the elite deltas (circular mean for yaw), with a floor on the spread."""
    mu = elites.mean(0)
    mu[3] = torch.atan2(torch.sin(elites[:, 3]).mean(), torch.cos(elites[:, 3]).mean())
    r = elites - mu
    r[:, 3] = torch.atan2(torch.sin(r[:, 3]), torch.cos(r[:, 3]))
    std = r.pow(2).mean(0).sqrt().clamp(min=torch.tensor([0.005, 0.005, 0.003, 0.05]))   # our choice of floors
    return mu, std


def rescore(problem, parts, deltas, seeds, like=None):
    """Mean f, mean goal probability and mean Eq. 1 cost of each delta over fresh contexts (query and
    scene subsamples, region draws), one per seed; the placed points returned are the last context's."""
    f, gp, cost = [], [], []
    for s in seeds:
        moved, fs, gs, _, cs = score(make_context(problem, s, like), parts, deltas, problem.camera)
        f.append(fs), gp.append(gs), cost.append(cs)
    return moved, torch.stack(f).mean(0), torch.stack(gp).mean(0), torch.stack(cost).mean(0)


def find_placement(problem, parts, seed=0, iters=C.N_ITERS, batch=C.BATCH, n_elite=C.N_ELITE,
                   budget=C.TIME_BUDGET, max_draws=C.MAX_DRAWS):
    """FINDPLACEMENT of Algorithm 1. Returns, of the N_elite lowest-cost feasible deltas seen, the one
    with the lowest re-scored mean cost, or None with the reason. budget: seconds, or None to stop
    only on max_draws (rounds of rejection sampling), which makes the plan independent of the clock."""
    t0 = time.perf_counter()
    ctx = make_context(problem, seed)
    found, history, reason = False, [], "no feasible sample"
    mu = std = None
    draws = 0
    for s in range(iters):
        rows = []
        n_ok = 0
        while n_ok < batch and draws < max_draws:
            if budget is not None and time.perf_counter() - t0 > budget:
                reason = reason if found else "time budget spent"
                break
            draws += 1
            if s == 0 or mu is None:
                delta = parts.sampler.sample(ctx, batch)                    # line 6: delta ~ pi
            else:
                delta = mu + std * torch.randn(batch, 4, generator=ctx.gen)  # line 8: delta ~ N(mu', Sigma')
                delta[:, 3] = torch.atan2(torch.sin(delta[:, 3]), torch.cos(delta[:, 3]))
            _, f, gp, ok, cost = score(ctx, parts, delta, problem.camera)
            rows.append((delta, f, gp, ok, cost))
            n_ok += int(ok.sum())
        if not rows:
            break
        delta, f, gp, ok, cost = (torch.cat([r[k] for r in rows]) for k in range(5))
        cost = torch.where(ok, cost, torch.full_like(cost, float("inf")))
        if ok.any():
            order = torch.argsort(cost)[: min(n_elite, int(ok.sum()))]    # lines 15-16
            mu, std = fit_gaussian(delta[order])                          # line 17
            found = True
        else:
            order = torch.zeros(0, dtype=torch.long)
        history.append(Iteration(delta.numpy(), ok.numpy(), f.numpy(), gp.numpy(), cost.numpy(), order.numpy(),
                                 None if mu is None else mu.numpy().copy(), None if std is None else std.numpy().copy()))
    seconds = time.perf_counter() - t0
    common = dict(iterations=history, seconds=seconds, o_j=ctx.o_j.numpy(), query_centroid=ctx.query.mean(0).numpy())
    if not found:
        return PlanResult(None, reason, float("inf"), 0.0, 0.0, None, **common)
    top = sorted((c, k, i) for k, it in enumerate(history) for i, c in enumerate(it.cost) if it.feasible[i])[:n_elite]
    cand = torch.as_tensor(np.stack([history[k].samples[i] for _, k, i in top]))
    seeds = [(seed + 1) * 7919 + k for k in range(C.RESCORE_DRAWS)]     # our choice of distinct seeds
    moved, f, gp, cost = rescore(problem, parts, cand, seeds, ctx)
    # Eq. 4 again on the means: a candidate whose mean goal probability fell to eps_rho or below
    # passed it by a lucky draw, and goes after every candidate that still passes
    order = torch.argsort(cost + 1e6 * (gp <= C.EPS_RHO).float(), stable=True)
    b = int(order[0])
    common.update(seconds=time.perf_counter() - t0, rescored=cand[order].numpy())
    return PlanResult(cand[b].numpy(), "ok", float(cost[b]), float(f[b]), float(gp[b]), moved[b].numpy(), **common)
