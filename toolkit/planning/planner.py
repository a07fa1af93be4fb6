"""Algorithm 1: placement planning by CEM with rejection sampling.

    minimise  c(delta) = lambda_f ||1 - f(x_i (+) delta, Z')||
                       + lambda_rho ||p_rho(x_i (+) delta, x_j) - rho_ij||   (Eq. 1)
    s.t.      Z' = T(Z, x_i (+) delta)        (Eq. 2, by construction)
              f > eps_f                        (Eq. 3)
              p_rho[rho_ij] > eps_rho          (Eq. 4)
              Pi(x_i (+) delta) = 1            (Eq. 5, the placed object is in the camera's view)

A goal over several anchors (ours): Problem.terms past the first add (goal, anchor) terms; Eq. 1's predicate
term and Eq. 4 then take every goal predicate of every term, and line 6 samples a mixture of the
per-anchor priors (prior_sample).

For pick and place (ours, not the paper's): Problem.reach keeps placements within the arm's
reach, and Problem.check_support asks that what the camera saw hold the placed object up
(seen_scene.py).  The result then carries what execution needs: the ranked candidates, the seen
scene and the query's footprint.

Iteration 0 samples delta from the prior pi, later ones from the Gaussian N(mu', Sigma')
fitted to the previous iteration's N_elite lowest-cost feasible samples.  Every candidate
of a batch is scored in one batched call.  Every iteration is kept for the viewer.

f is scored on random subsamples of the query and of the scene region, so one score is noisy,
and the lowest cost of hundreds of noisy scores is biased toward lucky draws.  At the end the
N_elite best feasible candidates are therefore scored again in RESCORE_DRAWS fresh contexts
(new subsamples), and the best mean cost wins among those whose mean goal probability still
passes eps_rho (our choice; the paper keeps the lowest single cost).

The sizes (B, N_elite, iterations, draws) and thresholds are a PlannerSettings (settings.py).
"""

import dataclasses
import time

import numpy as np
import torch

from .. import config as C
from ..models.networks import resample
from ..world import predicates as P
from ..world.seeds import rescore_seeds
from ..world.sensing import Camera
from ..world.transform import place
from . import seen_scene
from .parts import Context, Preset, Realism
from .problem import Iteration, PlanResult, Problem, check_problem, seen_for
from .settings import PlannerSettings

SPREAD_FLOOR = (0.005, 0.005, 0.003, 0.05)  # our choice: the CEM Gaussian's smallest std (m, m, m, rad)
LAST_IF_EQ4_FAILS = 1e6  # added to the re-scored cost of a candidate whose mean fails Eq. 4: it goes last


def _goal_vector(goal):
    for g in goal:
        if g not in P.INDEX:
            raise ValueError(f"unknown predicate {g!r}; choose from {', '.join(P.PREDICATES)}")
    vec, idx = torch.zeros(len(P.PREDICATES)), torch.tensor([P.INDEX[g] for g in goal], dtype=torch.long)
    vec[idx] = 1
    return vec, idx


def make_context(problem: Problem, seed: int = 0, like: Context | None = None) -> Context:
    """The parts' view of a problem: subsampled clouds (seeded), the goal, and for the support check
    the seen scene and the query's footprint (taken from the context `like` if given: a plan builds
    them once).  Each term after the first gets its own view (ctx.more): the same query and
    scene with that term's anchor and goal, so the parts score every term the same way."""
    gen = torch.Generator().manual_seed(seed)
    pts = torch.as_tensor(problem.points, dtype=torch.float32)
    lab = torch.as_tensor(problem.labels)
    q, a = pts[lab == problem.query], pts[lab == problem.anchor]
    if len(q) < C.MIN_VISIBLE_POINTS or len(a) < C.MIN_VISIBLE_POINTS:
        raise ValueError(f"query {problem.query} or anchor {problem.anchor} is not visible in the cloud")
    goal, idx = _goal_vector(problem.goal)
    rest = pts[lab != problem.query]
    rest = rest[torch.randperm(len(rest), generator=gen)[: C.SCENE_KEEP]]  # as many scene points as in training
    query, seen, foot = resample(q, C.OBJ_POINTS, gen), None, None
    if problem.check_support:
        seen, foot = (like.seen, like.footprint) if like is not None else seen_for(problem)
    ctx = Context(
        query,
        resample(a, C.OBJ_POINTS, gen),
        a.mean(0),
        rest,
        goal,
        idx,
        gen,
        problem.reach,
        seen,
        foot,
        problem.camera,
    )
    for g, anchor in problem.terms[1:]:
        a_t = pts[lab == anchor]
        vec, idx_t = _goal_vector(g)
        anchor_t = resample(a_t, C.OBJ_POINTS, gen)
        ctx.more.append(dataclasses.replace(ctx, anchor=anchor_t, o_j=a_t.mean(0), goal=vec, goal_idx=idx_t, more=[]))
    return ctx


def placed_footprint(ctx, delta):
    """The query's footprint and the ring around it (ctx.footprint) moved by each delta, as
    x_i (+) delta moves the query: (B, F, 3), (B, R, 3)."""
    return tuple(place(f, ctx.o_j, delta, o_i=ctx.query.mean(0)) for f in ctx.footprint)


def score(ctx: Context, parts: Preset, delta: torch.Tensor, camera: Camera, every: bool = True):
    """Eqs. 1, 3-5 for a batch of deltas, in one batched call of each model: the placed clouds,
    f, the goal probability, feasibility and the cost.  every=False (the planner's loop): f only
    where the goal and the other constraints hold, NaN elsewhere (`realism_where`)."""
    moved = place(ctx.query, ctx.o_j, delta)  # (B, N, 3)
    rho = parts.predicates(ctx, moved)  # (B, 10)
    goal_rho = torch.cat([rho[:, ctx.goal_idx]] + [parts.predicates(t, moved)[:, t.goal_idx] for t in ctx.more], 1)
    goal_p = goal_rho.min(1).values  # Eq. 4 on every goal predicate of every term
    in_view = torch.as_tensor(camera.in_view(moved.reshape(-1, 3).numpy()).reshape(moved.shape[:2]).all(1))
    s = parts.settings
    feasible = (goal_p > s.eps_rho) & in_view
    if ctx.reach is not None:  # for execution: within the arm's reach
        feasible &= moved.mean(1)[:, :2].norm(dim=1) < ctx.reach
    if ctx.seen is not None:  # ... and held up by what the camera saw
        feasible &= seen_scene.held_up(ctx.seen, *placed_footprint(ctx, delta))
    f = parts.realism(ctx, moved, delta) if every else realism_where(ctx, parts, moved, delta, feasible)
    eps_f = s.eps_f if uses_realism(parts.realism) else -1.0
    return moved, f, goal_p, feasible & (f > eps_f), eq1_cost(f, goal_rho, s.lambda_f, s.lambda_rho)


def realism_where(ctx: Context, parts: Preset, moved, delta, keep: torch.Tensor) -> torch.Tensor:
    """f of the rows `keep`, NaN elsewhere: a sample that fails the goal or another constraint is
    rejected whatever f says, and f is the costliest part of a score.  The discriminator's `rows`
    scores only those rows, each as its whole-batch call does (tests/test_planner.py); a realism part
    of the user's own, without `rows` (parts.Realism gives one), is called on the whole batch."""
    if isinstance(parts.realism, Realism):
        return parts.realism.rows(ctx, moved, delta, keep)
    return torch.where(keep, parts.realism(ctx, moved, delta), torch.tensor(float("nan")))


def uses_realism(realism) -> bool:
    """Whether Eq. 3's threshold applies to this realism part (parts.Realism.uses_realism; a part of
    the user's own that does not say: yes)."""
    return getattr(realism, "uses_realism", True)


def eq1_cost(f: torch.Tensor, goal_rho: torch.Tensor, lambda_f: float, lambda_rho: float) -> torch.Tensor:
    """Eq. 1 for a batch: lambda_f |1 - f| + lambda_rho ||rho_goal - 1||, f (B,), goal_rho (B, G)."""
    return lambda_f * (1 - f).abs() + lambda_rho * (goal_rho - 1).norm(dim=1)


def fit_gaussian(elites: torch.Tensor) -> tuple:
    """Mean and std of the elite deltas (circular mean for yaw), with a floor on the spread."""
    mu = elites.mean(0)
    mu[3] = torch.atan2(torch.sin(elites[:, 3]).mean(), torch.cos(elites[:, 3]).mean())
    r = elites - mu
    r[:, 3] = torch.atan2(torch.sin(r[:, 3]), torch.cos(r[:, 3]))
    std = r.pow(2).mean(0).sqrt().clamp(min=torch.tensor(SPREAD_FLOOR))
    return mu, std


def rescore(problem: Problem, parts: Preset, deltas: torch.Tensor, seeds: list, like: Context | None = None) -> tuple:
    """Mean f, mean goal probability and mean Eq. 1 cost of each delta over fresh contexts (query and
    scene subsamples, region draws), one per seed; the placed points returned are the last context's."""
    f, gp, cost = [], [], []
    for s in seeds:
        moved, fs, gs, _, cs = score(make_context(problem, s, like), parts, deltas, problem.camera)
        f.append(fs), gp.append(gs), cost.append(cs)
    return moved, torch.stack(f).mean(0), torch.stack(gp).mean(0), torch.stack(cost).mean(0)


def prior_sample(ctx: Context, sampler, n: int) -> torch.Tensor:
    """Line 6, delta ~ pi.  With several terms (ours), a mixture of the per-anchor priors: the n
    samples split evenly between the terms, each term's moved into the first anchor's frame."""
    if not ctx.more:
        return sampler.sample(ctx, n)
    terms = [ctx] + ctx.more
    out = []
    for k, t in enumerate(terms):
        d = sampler.sample(t, n // len(terms) + (k < n % len(terms))).clone()
        d[:, :3] += t.o_j - ctx.o_j
        out.append(d)
    return torch.cat(out)


def _iteration(ctx, parts, s, k, mu, std, draws, t0, camera):
    """One CEM iteration (lines 5-17): rounds of B samples until B are feasible or the draws run out.
    Returns the iteration (None if no round ran), the new Gaussian, the draws used and whether the
    time limit stopped it."""
    rows, n_ok = [], 0
    while n_ok < s.batch and draws < s.max_draws:
        if s.time_limit is not None and time.perf_counter() - t0 > s.time_limit:
            if not rows:
                return None, mu, std, draws, True
            it, mu, std = _keep(rows, s, mu, std, parts.refit or fit_gaussian)
            return it, mu, std, draws, True
        draws += 1
        if k == 0 or mu is None:
            delta = prior_sample(ctx, parts.sampler, s.batch)  # line 6: delta ~ pi
        else:
            delta = mu + std * torch.randn(s.batch, 4, generator=ctx.gen)  # line 8: delta ~ N(mu', Sigma')
            delta[:, 3] = torch.atan2(torch.sin(delta[:, 3]), torch.cos(delta[:, 3]))
        _, f, gp, ok, cost = score(ctx, parts, delta, camera, every=False)
        rows.append((delta, f, gp, ok, cost))
        n_ok += int(ok.sum())
    if not rows:
        return None, mu, std, draws, False
    it, mu, std = _keep(rows, s, mu, std, parts.refit or fit_gaussian)
    return it, mu, std, draws, False


def _keep(rows, s, mu, std, refit):
    """The iteration of these rounds, its elites (lines 15-16) and the Gaussian refit(elites) fitted
    to them (line 17)."""
    delta, f, gp, ok, cost = (torch.cat([r[k] for r in rows]) for k in range(5))
    cost = torch.where(ok, cost, torch.full_like(cost, float("inf")))
    order = torch.zeros(0, dtype=torch.long)
    if ok.any():
        order = torch.argsort(cost)[: min(s.n_elite, int(ok.sum()))]
        mu, std = refit(delta[order])
    it = Iteration(
        delta.numpy(),
        ok.numpy(),
        f.numpy(),
        gp.numpy(),
        cost.numpy(),
        order.numpy(),
        None if mu is None else mu.numpy().copy(),
        None if std is None else std.numpy().copy(),
    )
    return it, mu, std


def why_none(history: list, parts: Preset, s: PlannerSettings) -> str:
    """Why no sample was feasible: how often each constraint failed, over every sample drawn, in the
    order they are checked (f is scored only where the others hold: realism_where)."""
    if not history:
        return "no feasible sample: none drawn"
    f = np.concatenate([it.realism for it in history])
    gp = np.concatenate([it.goal_prob for it in history])
    goal_bad = gp <= s.eps_rho
    scored = ~np.isnan(f)
    real_bad = scored & (f <= s.eps_f) if uses_realism(parts.realism) else np.zeros_like(goal_bad)
    placed_bad = ~goal_bad & ~scored

    def pct(x):
        return f"{100 * x.mean():.0f}%"

    return (
        f"no feasible sample: of {len(f)} drawn, the goal (p_rho > eps_rho on every term) failed in {pct(goal_bad)},"
        f" {pct(placed_bad)} passed it but lay out of the camera's view, out of reach or not held up,"
        f" and realism (f > eps_f) failed in {pct(real_bad)}"
    )


def find_placement(
    problem: Problem, parts: Preset, seed: int = 0, settings: PlannerSettings | None = None, on_iteration=None
) -> PlanResult:
    """FINDPLACEMENT of Algorithm 1. Returns, of the N_elite lowest-cost feasible deltas seen, the one
    with the lowest re-scored mean cost, or None with the reason. settings: the preset's unless given.
    on_iteration(k, iteration), if given, sees each iteration as it ends (a viewer drawing as it goes).
    The same problem, parts, settings and seed give the same plan on any machine and any load."""
    s = settings or parts.settings
    check_problem(problem)
    t0 = time.perf_counter()
    ctx = make_context(problem, seed)
    history, mu, std, draws, stopped = [], None, None, 0, False
    for k in range(s.iters):
        it, mu, std, draws, stopped = _iteration(ctx, parts, s, k, mu, std, draws, t0, problem.camera)
        if it is None:
            break
        history.append(it)
        if on_iteration is not None:
            on_iteration(k, it)
        if stopped:
            break
    found = any(len(it.elites) for it in history)
    common = dict(
        iterations=history,
        seconds=time.perf_counter() - t0,
        o_j=ctx.o_j.numpy(),
        query_centroid=ctx.query.mean(0).numpy(),
        seen=ctx.seen,
        footprint=ctx.footprint,
    )
    if not found:
        reason = f"time limit of {s.time_limit} s reached (a safety stop)" if stopped else why_none(history, parts, s)
        return PlanResult(None, reason, float("inf"), 0.0, 0.0, None, **common)
    top = sorted((c, k, i) for k, it in enumerate(history) for i, c in enumerate(it.cost) if it.feasible[i])[
        : s.n_elite
    ]
    cand = torch.as_tensor(np.stack([history[k].samples[i] for _, k, i in top]))
    seeds = rescore_seeds(seed, s.rescore_draws)
    moved, f, gp, cost = rescore(problem, parts, cand, seeds, ctx)
    # Eq. 4 again on the means: a candidate whose mean goal probability fell to eps_rho or below
    # passed it by a lucky draw, and goes after every candidate that still passes
    order = torch.argsort(cost + LAST_IF_EQ4_FAILS * (gp <= s.eps_rho).float(), stable=True)
    b = int(order[0])
    common.update(seconds=time.perf_counter() - t0, rescored=cand[order].numpy())
    return PlanResult(cand[b].numpy(), "ok", float(cost[b]), float(f[b]), float(gp[b]), moved[b].numpy(), **common)
