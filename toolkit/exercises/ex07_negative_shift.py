"""Exercise 07: the discriminator's negatives, a real placement shifted 2-15 cm in a random direction."""

import tempfile

import numpy as np
import torch

from .. import config as C
from ..models.batches import negative_shift

NUMBER, NAME = "07", "negative_shift"
DRAWS = 4000  # our choice: shifts drawn to grade their lengths and directions

STARTER = f'''"""Exercise 07 (lesson 07, the discriminator): the negatives it learns to reject.

The discriminator f learns what a realistic placement looks like from real ones (objects where the
scene put them) and negatives: the same object shifted by 2 to 15 cm in a random direction, so it
floats, sinks into its support or cuts into a neighbour.  Write the shift.

Grade it: python -m toolkit check 07 --file THIS_FILE
"""

import torch

SHIFT = {C.NEG_SHIFT}  # metres: the shortest and the longest shift (the paper's 2-15 cm)


def negative_shift(gen: torch.Generator) -> torch.Tensor:
    """A (3,) shift in metres: its direction uniform over the sphere (every direction, up and down
    too, as likely), its length uniform between SHIFT[0] and SHIFT[1].  Draw every random number
    from `gen` (the same generator state gives the same shift).

    Hints: a vector of three normal draws (torch.randn(3, generator=gen)) divided by its norm points
    in a uniform direction; torch.rand(1, generator=gen) is uniform in [0, 1).
    """
    raise NotImplementedError
'''


OWN = ("toolkit.models.batches.negative_shift",)


def ask(student, args):
    """(DRAWS shifts from one generator seeded args[0], the first again from a fresh one), or
    ("shape", n) where a shift is not 3 numbers."""
    seed, n = args
    gen, got = torch.Generator().manual_seed(seed), []
    for _ in range(n):
        x = np.asarray(torch.as_tensor(student(gen), dtype=torch.float32)).reshape(-1)
        if x.size != 3:
            return ("shape", int(x.size))
        got.append(x)
    again = np.asarray(torch.as_tensor(student(torch.Generator().manual_seed(seed)), dtype=torch.float32)).reshape(-1)
    return np.stack(got), again


def _shifts(seed, n, direction="sphere", length=C.NEG_SHIFT, unit=1.0):
    """Shifts as the docstring asks, and as a mistake would draw them: no z, a box, a direction not
    made unit, lengths from 0, centimetres taken for metres."""
    gen, out = torch.Generator().manual_seed(seed), []
    for _ in range(n):
        u = torch.randn(3, generator=gen)
        if direction == "flat":
            u[2] = 0.0
        if direction == "box":
            out.append((torch.rand(3, generator=gen) * 2 - 1) * length[1] * unit)
            continue
        u = u / u.norm() if direction != "raw" else u
        out.append(u * (length[0] + (length[1] - length[0]) * torch.rand(1, generator=gen)) * unit)
    first = out[0].numpy()
    return torch.stack(out).numpy(), first


MISTAKES = [
    (lambda s, n: _shifts(s, n, "flat"), "z is never moved: a direction uniform over the sphere goes up and down too"),
    (
        lambda s, n: _shifts(s, n, unit=100.0),
        "your shifts are in centimetres: the toolkit works in metres (2-15 cm is 0.02-0.15)",
    ),
    (
        lambda s, n: _shifts(s, n, "box"),
        "you drew each axis uniformly: that fills a box, whose corners are farther than 15 cm and whose"
        " lengths are not uniform; draw a unit direction, then a length",
    ),
    (
        lambda s, n: _shifts(s, n, "raw"),
        "your direction is not made unit: divide the normal draws by their norm before scaling by the length",
    ),
    (lambda s, n: _shifts(s, n, length=(0.0, C.NEG_SHIFT[1])), "your lengths start at 0: the shortest shift is 2 cm"),
]


def cases() -> list:
    return [{"what": f"{DRAWS} shifts from one generator", "args": (7, DRAWS)}]


def _stats(draws) -> dict:
    n = np.linalg.norm(draws, axis=1)
    u = draws / np.maximum(n[:, None], 1e-9)
    q1, q99 = np.quantile(n, [0.01, 0.99])
    return {
        "short": float(n.min()),
        "long": float(n.max()),
        "mean": float(n.mean()),
        "share": (u**2).mean(0),
        "q1": q1,
        "q99": q99,
    }


def matches(case, answer, want) -> bool:
    if not (isinstance(answer, tuple) and len(answer) == 2 and isinstance(answer[0], np.ndarray)):
        return False
    a, b = _stats(answer[0]), _stats(want[0])  # alike in distribution: the same draws need not come in the same order
    close = all(abs(a[k] - b[k]) <= 0.005 + 0.05 * abs(b[k]) for k in ("q1", "q99", "mean"))
    return close and bool(np.abs(a["share"] - b["share"]).max() < 0.03)


def judge(case, answer) -> tuple:
    if isinstance(answer, tuple) and isinstance(answer[0], str):
        return False, f"a shift is 3 numbers (x, y, z), not {answer[1]}"
    draws, again = answer
    st, lo, hi = _stats(draws), *C.NEG_SHIFT
    faults = []
    if not np.array_equal(draws[0], again):
        faults.append("the same generator state gave two different shifts: draw every number from gen")
    if st["short"] < lo - 1e-6:
        faults.append(f"your shortest shift is {100 * st['short']:.2f} cm (at least 2 cm)")
    if st["long"] > hi + 1e-6:
        faults.append(f"your longest shift is {st['long']:.3f} m (at most 0.15 m)")
    if abs(st["mean"] - (lo + hi) / 2) > 0.003:
        faults.append(f"your shifts' mean length is {100 * st['mean']:.1f} cm; lengths uniform in 2-15 cm average 8.5")
    if np.abs(st["share"] - 1 / 3).max() > 0.03:
        shares = ", ".join(f"{v:.2f}" for v in st["share"])
        faults.append(f"your directions give x, y, z {shares} of the squared length; uniform ones a third each")
    lean = draws.mean(0) / max(float(np.linalg.norm(draws, axis=1).mean()), 1e-9)
    if np.abs(lean).max() > 0.05:
        faults.append(f"your directions lean one way (mean {np.round(lean, 2).tolist()}): every direction as likely")
    return not faults, "; ".join(faults)


def pipeline(student, out):
    """The shipped f on real placements against the student's negatives, and against the toolkit's."""
    from ..models import batches as X
    from ..models.metrics import roc_auc
    from ..world import dataset
    from .stage import models

    _, disc = models()
    with tempfile.TemporaryDirectory() as d:
        dataset.generate(d, 3, seed=71, progress=False)
        scenes = X.load_scenes(d)
    idx = X.object_index(scenes)
    auc = {}
    for who, shift in (("toolkit", negative_shift), ("yours", student)):
        gen = torch.Generator().manual_seed(0)
        pick = torch.randint(len(idx), (200,), generator=gen)
        neg = torch.rand(200, generator=gen) < 0.5
        with torch.no_grad():
            q, reg = X.discriminator_batch(scenes, [idx[i] for i in pick], gen, neg, shift_of=shift)
            scores = torch.sigmoid(disc(q, reg)).numpy()
        auc[who], real = roc_auc(scores, ~neg.numpy()), int((~neg).sum())
    line = (
        f"the shipped f tells {real} real placements from your negatives with ROC AUC {auc['yours']:.3f}"
        f" (from the toolkit's: {auc['toolkit']:.3f}; 0.5 is chance)"
    )
    return line, None
