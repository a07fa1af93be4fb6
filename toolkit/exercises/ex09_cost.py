"""Exercise 09: Eq. 1, the cost the planner ranks its samples by; its weights are Table 1's ablations."""

import torch

from ..planning.planner import eq1_cost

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


def _why(got, f, rho, lf, lr) -> str:
    if torch.allclose(got, lf * (1 - f).abs() + lr * (rho - 1).pow(2).sum(1), atol=1e-5):
        return "you squared the norm: Eq. 1 takes ||goal_rho - 1||, the square root of the sum of squares"
    if torch.allclose(got, lr * (1 - f).abs() + lf * (rho - 1).norm(dim=1), atol=1e-5):
        return "you swapped the weights: lambda_f weighs realism, lambda_rho the predicates"
    if torch.allclose(got, lf * (1 - f).abs() + lr * (rho - 1).abs().sum(1), atol=1e-5) and rho.shape[1] > 1:
        return "you summed |rho - 1|: Eq. 1 takes the Euclidean norm over the goal's predicates"
    return "compare each term with the docstring"


def cases(student):
    for what, f, rho, lf, lr in _inputs():
        want = eq1_cost(f, rho, lf, lr)
        got = torch.as_tensor(student(f.clone(), rho.clone(), lf, lr), dtype=torch.float32).reshape(-1)
        if got.shape != want.shape:
            yield False, f"{what}: return one cost per placement, shape {tuple(want.shape)}, not {tuple(got.shape)}"
            continue
        k = int((got - want).abs().argmax())
        yield (
            torch.allclose(got, want, atol=1e-4),
            (
                f"{what}: for placement {k} (f {float(f[k]):.3f}, goal_rho {[round(float(v), 3) for v in rho[k]]})"
                f" you gave {float(got[k]):.3f}, Eq. 1 gives {float(want[k]):.3f}: {_why(got, f, rho, lf, lr)}"
            ),
        )


def pipeline(student, out):
    """A task's first batch of prior samples, scored by the real models: the elites each cost keeps,
    with lambda_f 100 (full_lf100) and 1 (full_lf1)."""
    from ..planning import Problem, make_context, parts
    from ..planning.planner import prior_sample
    from ..world.transform import place
    from .stage import models, tasks_with_goal

    rel, disc = models()
    preset = parts.preset("full_lf100", rel, disc)
    lines = []
    for s, task in tasks_with_goal(("left_of", "right_of"), 3)[:2]:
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
