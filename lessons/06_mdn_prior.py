"""Lesson 06: the MDN pose prior pi(x_i, x_j, Z, rho).

Where might the query go?  The prior answers before any search: a mixture density network reads
the query's cloud (about its own centroid), the anchor's and the scene region around the anchor
(each through PointNet++) and the goal rho, and predicts a K = 6 component Gaussian mixture over
delta = (dx, dy, dz, dyaw), the query's new centroid relative to the anchor's:

    pi(delta) = sum_k alpha_k N(delta; mu_k, diag(sigma_k^2))

It is trained with the negative log-likelihood of the deltas the scenes really show.  We ask it
for "right_of" and for "behind" on a held-out task and draw its samples, a colour per component,
with each component's mean as a large dot of the same colour.
"""

# %% setup: a task of novel objects (YCB scans by default) and the shipped models
import numpy as np
import torch

from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import Problem, make_context, parts
from toolkit.viewer import PALETTE, framing, spotlight
from toolkit.viewer.drawing import above_floor
from toolkit.world.sensing import Sensor
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--goals", default="right_of,behind", help="comma-separated goals, one step each")


TRY_THIS = (
    "--goals left_of,in_front_of",
    "Other directions: the mixture moves to the anchor's other sides; a "
    "component whose side is off the counter or hidden keeps little weight.",
)

with Lesson("06_mdn_prior", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    task = make_task(L.args.seed, object_set=L.args.objects)
    with Sensor(task.world) as camera:  # the start page's picture: the task's objects lit up
        view = camera.observe(rgb=True)
    L.thumbnail(spotlight(view.rgb, view.seg, {task.anchor: (0.1, 0.9, 1.0)}))
    names = dict(enumerate(task.names, start=1))
    L.viewer.world(task.world)
    L.viewer.task(names, task.query, task.anchor, task.goal)
    keep = above_floor(task.obs.points)
    L.viewer.cloud("cloud/scene", task.obs.points[keep], task.obs.labels[keep], keep=True)
    n = L.sizes.prior_samples
    for k in range(6):
        L.viewer.mark(f"prior component {k + 1} (samples; its mean: a large dot)", PALETTE[1 + k % 9])

    # %% one mixture per goal
    # The sampler (planning/parts.py, `MDNSampler`) runs the network once per problem and draws
    # from its mixture: a component by its weight alpha_k, then delta ~ N(mu_k, sigma_k).
    for goal in L.args.goals.split(","):
        task.goal = (goal,)
        ctx = make_context(Problem.of(task), seed=0)
        la, mu, ls = parts.MDNSampler(rel).mixture(ctx)
        comp = torch.multinomial(la.exp(), n, replacement=True, generator=ctx.gen)
        d = mu[comp] + torch.randn(n, 4, generator=ctx.gen) * ls[comp].exp()
        centres = (ctx.o_j + d[:, :3]).numpy()
        L.viewer.step(
            f"{n} samples of pi for {goal}: the query's centroid, a colour per component",
            framing(np.r_[centres, ctx.anchor.numpy()]),
        )
        L.viewer.points(f"prior/{goal}/samples", centres, PALETTE[1 + comp.numpy() % 9], 0.01)
        means = (ctx.o_j + mu[:, :3]).numpy()
        L.viewer.points(f"prior/{goal}/means", means, PALETTE[1 + np.arange(len(mu)) % 9], 0.035)
        L.say(f"{goal}: component weights " + ", ".join(f"{w:.2f}" for w in la.exp().tolist()))
        frac = float((d[:, 1] < 0).float().mean()) if goal == "right_of" else float((d[:, 0] > 0).float().mean())
        if goal in ("right_of", "behind"):
            L.figure(f"{goal}: samples on the goal's side of the anchor (%)", 100 * frac)
