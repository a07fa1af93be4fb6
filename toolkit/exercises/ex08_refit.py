"""Exercise 08: the CEM refit (Algorithm 1, line 17): the Gaussian of the elite deltas."""

import math

import torch

from ..planning.planner import SPREAD_FLOOR, fit_gaussian

NUMBER, NAME = "08", "fit_gaussian"

STARTER = f'''"""Exercise 08 (lesson 08, the planner): Algorithm 1's line 17, the CEM refit.

After each iteration the planner keeps its N_elite lowest-cost feasible samples, the elites, and
draws the next samples from a Gaussian fitted to them.  Write that fit.

Grade it: python -m toolkit check 08 --file THIS_FILE
"""

import torch

SPREAD_FLOOR = {SPREAD_FLOOR}  # the smallest std kept (m, m, m, rad): the search never collapses


def fit_gaussian(elites: torch.Tensor) -> tuple:
    """elites: (K, 4) deltas (dx, dy, dz, dyaw) -> (mu, std), each (4,).

    mu: the mean of each column; yaw is an angle, so its mean is the circular one,
        atan2(mean sin(yaw), mean cos(yaw)) (the mean of 3.1 and -3.1 rad is pi, not 0).
    std: the root mean square of each column's residual elites - mu, the yaw residual wrapped into
        (-pi, pi] (atan2(sin r, cos r)), and no smaller than SPREAD_FLOOR.

    Hints: torch.atan2, torch.sin, torch.cos; .clamp(min=torch.tensor(SPREAD_FLOOR)); do not change
    `elites` in place.
    """
    raise NotImplementedError
'''


def _elite_sets():
    """Deterministic elite sets: spread ones, tight ones (the floor), yaw across +-pi, a single elite."""
    g = torch.Generator().manual_seed(8)
    out = []
    for k, (spread, yaw0) in enumerate([(0.05, 0.3), (0.002, 1.0), (0.08, math.pi - 0.05), (0.03, -math.pi + 0.02)]):
        e = torch.randn(10 + 3 * k, 4, generator=g) * torch.tensor([spread, spread, spread / 4, 0.3])
        e += torch.tensor([0.1, -0.2, 0.05, yaw0])
        e[:, 3] = torch.atan2(torch.sin(e[:, 3]), torch.cos(e[:, 3]))
        out.append(e)
    out.append(torch.tensor([[0.12, 0.0, 0.01, 2.0]]))
    return out


def _why(elites, mu, std, ref_mu, ref_std) -> str:
    yaw_mean = float(elites[:, 3].mean())
    if abs(float(mu[3]) - yaw_mean) < 1e-4 and abs(yaw_mean - float(ref_mu[3])) > 1e-4:
        return "your mean yaw is the plain mean of the angles; take the circular mean, atan2(mean sin, mean cos)"
    if torch.allclose(mu, ref_mu, atol=1e-5):
        raw = (elites - ref_mu).pow(2).mean(0).sqrt()
        if torch.allclose(std, raw, atol=1e-5):
            return "your std goes below SPREAD_FLOOR: clamp it from below"
        if torch.allclose(std, (elites - ref_mu).pow(2).mean(0).clamp(min=torch.tensor(SPREAD_FLOOR)), atol=1e-5):
            return "your std is the variance: take its square root"
        if abs(float(std[3]) - float(ref_std[3])) > 1e-4:
            return "your yaw std is off: wrap the yaw residual elites - mu into (-pi, pi] before squaring it"
    return "compare column by column with the docstring"


def cases(student):
    for n, e in enumerate(_elite_sets()):
        ref_mu, ref_std = fit_gaussian(e.clone())
        given = e.clone()
        got = student(given)
        if not (isinstance(got, tuple) and len(got) == 2):
            yield False, f"elite set {n}: fit_gaussian should return (mu, std), not {type(got).__name__}"
            continue
        mu, std = (torch.as_tensor(x, dtype=torch.float32).reshape(-1) for x in got)
        if mu.shape != (4,) or std.shape != (4,):
            yield False, f"elite set {n}: mu and std should each hold 4 numbers, not {mu.numel()} and {std.numel()}"
            continue
        if not torch.equal(given, e):
            yield False, f"elite set {n}: your fit_gaussian changed the elites in place; work on a copy"
            continue
        yaw_ok = abs(math.remainder(float(mu[3] - ref_mu[3]), 2 * math.pi)) < 1e-4
        ok = torch.allclose(mu[:3], ref_mu[:3], atol=1e-5) and yaw_ok and torch.allclose(std, ref_std, atol=1e-5)
        yield (
            ok,
            (
                f"elite set {n} ({len(e)} elites, yaws {float(e[:, 3].min()):.2f} to {float(e[:, 3].max()):.2f} rad):"
                f" you gave mu {_fmt(mu)}, std {_fmt(std)}; the refit is mu {_fmt(ref_mu)}, std {_fmt(ref_std)}: "
                + _why(e, mu, std, ref_mu, ref_std)
            ),
        )


def _fmt(x) -> str:
    return "(" + ", ".join(f"{float(v):.4f}" for v in x) + ")"


def pipeline(student, out):
    """Algorithm 1 with the student's refit on line 17, beside the toolkit's, on three tasks."""
    from .stage import plan_beside, tasks_with_goal

    def swap(preset):
        preset.refit = student
        return preset

    tasks = tasks_with_goal(("left_of", "right_of", "in_front_of", "behind"), 3)
    return plan_beside(tasks, swap, out, NUMBER, "exercise 08: your refit inside Algorithm 1")
