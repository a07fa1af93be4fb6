"""Exercise 09: Eq. 1, the cost the planner ranks its samples by; its weights are Table 1's ablations."""

import torch

from ..planning.planner import eq1_cost
from ..planning.settings import DEFAULT_PRESET

NUMBER, NAME = "09", "eq1_cost"

STARTER = '''"""Exercise 09 (lesson 09, ablations): Eq. 1, the planner's cost.

The planner ranks each batch of candidate placements by a cost and keeps the lowest as its elites.
The cost weighs how unrealistic a placement looks (the discriminator's f) against how far the goal's
predicates are from holding; Table 1's full_lf100 and full_lf1 differ only in lambda_f (100 or 1).

Grade it: python -m toolkit check 09 --file THIS_FILE
"""

import torch


def eq1_cost(f: torch.Tensor, goal_rho: torch.Tensor, lambda_f: float, lambda_rho: float) -> torch.Tensor:
    """f (B,): each placement's realism in [0, 1]; goal_rho (B, G): the probability of each goal
    predicate (G of them) -> (B,) costs:

        lambda_f * |1 - f|  +  lambda_rho * || goal_rho - 1 ||   (the Euclidean norm over the G predicates)

    Hints: (goal_rho - 1).norm(dim=1); a lower cost is a better placement.
    """
    raise NotImplementedError
'''


def _inputs():
    g = torch.Generator().manual_seed(9)
    out = []
    for lf, lr, G in ((100.0, 1.0, 1), (1.0, 1.0, 1), (100.0, 1.0, 3), (0.0, 2.0, 2)):
        f, rho = torch.rand(50, generator=g), torch.rand(50, G, generator=g)
        out.append((f"lambda_f {lf:g}, lambda_rho {lr:g}, {G} goal predicate{'s' if G > 1 else ''}", f, rho, lf, lr))
    return out


OWN = ("toolkit.planning.planner.eq1_cost",)


def _cost(f, rho, lf, lr, term="norm", swapped=False, rho_weight=True) -> torch.Tensor:
    """Eq. 1 as the docstring states it, and as a mistake would write it instead: the squared norm,
    the sum of |rho - 1|, the mean of |rho - 1|, the weights swapped, lambda_rho left out."""
    if swapped:
        lf, lr = lr, lf
    r = rho - 1
    goal = {"norm": r.norm(dim=1), "squared": r.pow(2).sum(1), "sum": r.abs().sum(1), "mean": r.abs().mean(1)}[term]
    return lf * (1 - f).abs() + (lr if rho_weight else 1.0) * goal


MISTAKES = [
    (
        lambda *a: _cost(*a, term="squared"),
        "you squared the norm: Eq. 1 takes ||goal_rho - 1||, the root of the sum of squares",
    ),
    (lambda *a: _cost(*a, swapped=True), "you swapped the weights: lambda_f weighs realism, lambda_rho the predicates"),
    (
        lambda *a: _cost(*a, term="sum"),
        "you summed |rho - 1|: Eq. 1 takes the Euclidean norm over the goal's predicates",
    ),
    (
        lambda *a: _cost(*a, term="mean"),
        "you averaged |rho - 1|: Eq. 1 takes the Euclidean norm over the goal's predicates",
    ),
    (lambda *a: _cost(*a, rho_weight=False), "lambda_rho is missing: it weighs the predicates' term"),
]


def cases() -> list:
    return [{"what": what, "args": (f, rho, lf, lr)} for what, f, rho, lf, lr in _inputs()]


def _costs(answer):
    try:
        return torch.as_tensor(answer, dtype=torch.float32).reshape(-1)
    except (TypeError, ValueError, RuntimeError):
        return None


def matches(case, answer, want) -> bool:
    got = _costs(answer)
    return got is not None and got.shape == want.shape and bool(torch.allclose(got, want.float(), atol=1e-4))


def judge(case, answer) -> tuple:
    what, (f, rho, lf, lr) = case["what"], case["args"]
    want, got = eq1_cost(f, rho, lf, lr), _costs(answer)
    if got is None or got.shape != want.shape:
        shape = "a number" if got is None else tuple(got.shape)
        return False, f"{what}: return one cost per placement, shape {tuple(want.shape)}, not {shape}"
    k = int((got - want).abs().argmax())
    said = (
        f"{what}: for placement {k} (f {float(f[k]):.3f}, goal_rho {[round(float(v), 3) for v in rho[k]]})"
        f" you gave {float(got[k]):.3f}, Eq. 1 gives {float(want[k]):.3f}"
    )
    return matches(case, answer, want), said


def pipeline(student, out):
    """A task's first batch of prior samples, scored by the real models: the elites each cost keeps,
    with lambda_f 100 (full_lf100) and 1 (full_lf1)."""
    from ..planning import Problem, make_context, parts
    from ..planning.planner import prior_sample
    from ..world.transform import place
    from .stage import STAGE_TASKS, models, tasks_with_goal

    rel, disc = models()
    preset = parts.preset(DEFAULT_PRESET, rel, disc)
    lines = []
    for s, task in tasks_with_goal(("left_of", "right_of"), STAGE_TASKS):
        ctx = make_context(Problem.of(task), seed=s)
        with torch.no_grad():
            delta = prior_sample(ctx, preset.sampler, preset.settings.batch)
            moved = place(ctx.query, ctx.o_j, delta)
            f, rho = preset.realism(ctx, moved, delta), preset.predicates(ctx, moved)[:, ctx.goal_idx]
        for lf in (100.0, 1.0):
            k = preset.settings.n_elite
            mine = set(torch.argsort(torch.as_tensor(student(f, rho, lf, 1.0)).reshape(-1))[:k].tolist())
            ref = set(torch.argsort(eq1_cost(f, rho, lf, 1.0))[:k].tolist())
            mean_f = float(f[list(mine)].mean())
            same = len(mine & ref)
            lines.append(
                f"task {s}, lambda_f {lf:g}: {same} of your {k} elites are the planner's (mean f {mean_f:.2f})"
            )
    return "; ".join(lines), None
