"""Exercise 07: the discriminator's negatives, a real placement shifted 2-15 cm in a random direction."""

import tempfile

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


def _draws(student, seed):
    gen = torch.Generator().manual_seed(seed)
    return torch.stack([torch.as_tensor(student(gen), dtype=torch.float32).reshape(-1) for _ in range(DRAWS)])


def cases(student):
    first = torch.as_tensor(student(torch.Generator().manual_seed(7)), dtype=torch.float32)
    if first.numel() != 3:
        yield False, f"a shift is 3 numbers (x, y, z), not {first.numel()}"
        return
    again = torch.as_tensor(student(torch.Generator().manual_seed(7)), dtype=torch.float32)
    yield torch.equal(first.reshape(-1), again.reshape(-1)), "the same generator state gave two shifts: draw from gen"
    x = _draws(student, 7)
    n = x.norm(dim=1)
    lo, hi = C.NEG_SHIFT
    short, long_ = float((n < lo - 1e-6).float().mean()), float((n > hi + 1e-6).float().mean())
    yield (
        short == 0,
        f"{100 * short:.0f}% of your shifts are shorter than 2 cm (the shortest {100 * float(n.min()):.2f} cm)",
    )
    yield (
        long_ == 0,
        (f"{100 * long_:.0f}% of your shifts are longer than 15 cm (the longest {float(n.max()):.3f} m): use metres"),
    )
    mean_len = float(n.mean())
    yield (
        abs(mean_len - (lo + hi) / 2) < 0.003,
        (f"your shifts' mean length is {100 * mean_len:.1f} cm; lengths uniform in 2-15 cm average 8.5 cm"),
    )
    u = x / n[:, None].clamp(min=1e-9)
    share = (u**2).mean(0)
    flat = " (z is never moved: shift up and down too)" if share[2] < 0.01 else ""
    yield (
        bool((share - 1 / 3).abs().max() < 0.03),
        (
            f"your directions give x, y, z {', '.join(f'{float(v):.2f}' for v in share)} of the squared length;"
            f" uniform directions give a third each{flat}"
        ),
    )
    lean = [round(float(v), 2) for v in u.mean(0)]
    yield bool(u.mean(0).abs().max() < 0.05), f"your directions lean one way (mean {lean}): every direction as likely"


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
