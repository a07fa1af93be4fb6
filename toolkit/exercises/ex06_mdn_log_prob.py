"""Exercise 06: the MDN prior's log-density, log pi(delta), which its training minimises the negative of."""

import math

import torch

from ..models.networks import mdn_log_prob

NUMBER, NAME = "06", "mdn_log_prob"

STARTER = '''"""Exercise 06 (lesson 06, the MDN prior): log pi(delta) of a mixture density network.

For a query and an anchor the MDN outputs a mixture of K diagonal Gaussians over delta = (dx, dy,
dz, dyaw): log weights log_alpha (K,), means mu (K, 4), log standard deviations log_sigma (K, 4).
Training minimises the negative of log pi(delta) on the true deltas; the planner samples from it.

Grade it: python -m toolkit check 06 --file THIS_FILE
"""

import math

import torch


def mdn_log_prob(log_alpha, mu, log_sigma, delta):
    """log_alpha (B, K), mu (B, K, 4), log_sigma (B, K, 4), delta (B, 4) -> (B,) log pi(delta):

        log sum_k alpha_k N(delta; mu_k, diag(sigma_k^2)),  sigma_k = exp(log_sigma_k),

    each Gaussian's log-density  -1/2 sum_d (r_d / sigma_d)^2 - sum_d log sigma_d - (4/2) log(2 pi),
    r = delta - mu_k, its yaw component wrapped into (-pi, pi] (yaw 3.1 and -3.1 are 0.08 rad apart).

    Hints: delta.unsqueeze(1) - mu broadcasts over k; torch.atan2(torch.sin(r), torch.cos(r)) wraps;
    torch.logsumexp(log_alpha + per_component, -1) sums in log space without overflow.
    """
    raise NotImplementedError
'''


def _mixture(g, b, k, spread=1.0):
    log_alpha = torch.log_softmax(torch.randn(b, k, generator=g), -1)
    mu = torch.randn(b, k, 4, generator=g) * torch.tensor([0.1, 0.1, 0.03, 2.0])
    log_sigma = torch.randn(b, k, 4, generator=g) * 0.5 + math.log(0.05 * spread)
    return log_alpha, mu, log_sigma


def _inputs():
    g = torch.Generator().manual_seed(6)
    out = []
    for k in (1, 3, 5):
        la, mu, ls = _mixture(g, 6, k)
        delta = mu[:, 0] + torch.randn(6, 4, generator=g) * 0.05
        out.append((f"{k} components, deltas near the first mean", la, mu, ls, delta))
    la, mu, ls = _mixture(g, 4, 2)
    mu[..., 3] = math.pi - 0.02
    delta = mu[:, 0].clone()
    delta[:, 3] = -math.pi + 0.02  # 0.04 rad from the means, across the +-pi seam
    out.append(("yaws across the +-pi seam", la, mu, ls, delta))
    la, mu, ls = torch.zeros(1, 1), torch.zeros(1, 1, 4), torch.zeros(1, 1, 4)
    out.append(("one unit Gaussian, delta at its mean", la, mu, ls, torch.zeros(1, 4)))
    la, mu, ls = torch.zeros(1, 1), torch.zeros(1, 1, 4), torch.full((1, 1, 4), math.log(0.1))
    out.append(("one Gaussian of sigma 0.1, delta at its mean", la, mu, ls, torch.zeros(1, 4)))
    return out


OWN = ("toolkit.models.networks.mdn_log_prob",)


def _log_prob(log_alpha, mu, log_sigma, delta, wrap=True, constant=True, weights=True, mix="logsumexp", sigma="exp"):
    """log pi(delta) as the docstring states it, and as a mistake would compute it instead: the yaw
    left unwrapped, the 2 pi constant left out, the weights left out, the components summed or the
    largest taken in place of log-sum-exp, log_sigma used as sigma."""
    r = delta.unsqueeze(1) - mu
    if wrap:
        r = torch.cat([r[..., :3], torch.atan2(torch.sin(r[..., 3:]), torch.cos(r[..., 3:]))], -1)
    s = log_sigma.exp() if sigma == "exp" else log_sigma
    per = -0.5 * ((r / s) ** 2).sum(-1) - torch.log(s).sum(-1) - (2 * math.log(2 * math.pi) if constant else 0.0)
    per = per + (log_alpha if weights else 0.0)
    if mix == "sum":
        return per.sum(-1)
    return per.max(-1).values if mix == "max" else torch.logsumexp(per, -1)


MISTAKES = [
    (lambda *a: _log_prob(*a, wrap=False), "wrap the yaw residual into (-pi, pi]: atan2(sin r, cos r)"),
    (
        lambda *a: _log_prob(*a, constant=False),
        "the Gaussian's constant is missing: each log-density has -(4/2) log(2 pi)",
    ),
    (
        lambda *a: _log_prob(*a, weights=False),
        "the mixture weights are missing: add log_alpha to each component's log-density",
    ),
    (
        lambda *a: _log_prob(*a, mix="sum"),
        "you summed the components' log-densities: the mixture is log sum_k alpha_k N_k (logsumexp over k)",
    ),
    (lambda *a: _log_prob(*a, mix="max"), "you kept the likeliest component only: the mixture sums all k (logsumexp)"),
]


def cases() -> list:
    return [{"what": what, "args": (la, mu, ls, delta)} for what, la, mu, ls, delta in _inputs()]


def _tensor(answer):
    try:
        return torch.as_tensor(answer, dtype=torch.float32)
    except (TypeError, ValueError, RuntimeError):
        return None


def matches(case, answer, want) -> bool:
    got = _tensor(answer)
    return got is not None and got.shape == want.shape and torch.allclose(got, want.float(), atol=1e-4, rtol=1e-5)


def judge(case, answer) -> tuple:
    what, args = case["what"], case["args"]
    want, got = mdn_log_prob(*args), _tensor(answer)
    if got is None or got.shape != want.shape:
        shape = "a number" if got is None else tuple(got.shape)
        return False, f"{what}: return one log-density per delta, shape {tuple(want.shape)}, not {shape}"
    k = int((got - want).abs().argmax())
    return matches(
        case, answer, want
    ), f"{what}: for delta {k} you gave {float(got[k]):.4f}, log pi is {float(want[k]):.4f}"
