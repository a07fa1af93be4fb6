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


OWN = ("toolkit.planning.planner.fit_gaussian",)


def _fit(elites, circular=True, wrap=True, ddof=0, floor=True, root=True) -> tuple:
    """The refit as the docstring states it, and as a mistake would make it instead: the plain mean
    of the yaws, the yaw residual unwrapped, the n - 1 deviation, no floor, the variance."""
    e = elites.double()
    mu = e.mean(0)
    if circular:
        mu[3] = torch.atan2(torch.sin(e[:, 3]).mean(), torch.cos(e[:, 3]).mean())
    r = e - mu
    if wrap:
        r[:, 3] = torch.atan2(torch.sin(r[:, 3]), torch.cos(r[:, 3]))
    var = r.pow(2).sum(0) / (len(e) - ddof) if len(e) > ddof else torch.full((4,), float("nan"), dtype=e.dtype)
    std = var.sqrt() if root else var
    if floor:
        std = torch.maximum(std, torch.tensor(SPREAD_FLOOR, dtype=e.dtype))
    return mu.float(), std.float()


MISTAKES = [
    (
        lambda e: _fit(e, circular=False),
        "your mean yaw is the plain mean of the angles: take the circular mean, atan2(mean sin, mean cos)",
    ),
    (
        lambda e: _fit(e, wrap=False),
        "your yaw std is off: wrap the yaw residual elites - mu into (-pi, pi] before squaring it",
    ),
    (
        lambda e: _fit(e, ddof=1),
        "you divided by n - 1 (the sample estimate); the refit is the root mean square over the n elites",
    ),
    (lambda e: _fit(e, floor=False), "your std goes below SPREAD_FLOOR: clamp it from below"),
    (lambda e: _fit(e, root=False), "your std is the variance: take its square root"),
]


def cases() -> list:
    out = []
    for n, e in enumerate(_elite_sets()):
        yaws = f"yaws {float(e[:, 3].min()):.2f} to {float(e[:, 3].max()):.2f} rad"
        out.append({"what": f"elite set {n} ({len(e)} elites, {yaws})", "args": (e,)})
    return out


def _pair(answer):
    if not (isinstance(answer, tuple) and len(answer) == 2):
        return None
    try:
        return tuple(torch.as_tensor(x, dtype=torch.float32).reshape(-1) for x in answer)
    except (TypeError, ValueError, RuntimeError):
        return None


def matches(case, answer, want) -> bool:
    got = _pair(answer)
    if got is None or got[0].shape != (4,) or got[1].shape != (4,):
        return False
    (mu, std), (ref_mu, ref_std) = got, want
    yaw_ok = abs(math.remainder(float(mu[3] - ref_mu[3]), 2 * math.pi)) < 1e-4
    same_std = torch.allclose(std, ref_std.float(), atol=1e-5, equal_nan=True)
    return bool(torch.allclose(mu[:3], ref_mu[:3].float(), atol=1e-5) and yaw_ok and same_std)


def judge(case, answer) -> tuple:
    what, (e,) = case["what"], case["args"]
    got = _pair(answer)
    if got is None:
        return False, f"{what}: fit_gaussian should return (mu, std), not {type(answer).__name__}"
    if got[0].shape != (4,) or got[1].shape != (4,):
        return False, f"{what}: mu and std should each hold 4 numbers, not {got[0].numel()} and {got[1].numel()}"
    want = fit_gaussian(e.clone())
    said = (
        f"{what}: you gave mu {_fmt(got[0])}, std {_fmt(got[1])}; the refit is mu {_fmt(want[0])}, std {_fmt(want[1])}"
    )
    return matches(case, answer, want), said


def _fmt(x) -> str:
    return "(" + ", ".join(f"{float(v):.4f}" for v in x) + ")"


def pipeline(student, out):
    """Algorithm 1 with the student's refit on line 17, beside the toolkit's, on three tasks."""
    from .stage import STAGE_TASKS, plan_beside, tasks_with_goal

    def swap(preset):
        preset.refit = student
        return preset

    tasks = tasks_with_goal(("left_of", "right_of", "in_front_of", "behind"), STAGE_TASKS)
    return plan_beside(tasks, swap, out, NUMBER, "exercise 08: your refit inside Algorithm 1")
