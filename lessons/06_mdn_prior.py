"""Lesson 06: the MDN pose prior pi(x_i, x_j, Z, rho).

The prior predicts a K-component Gaussian mixture over delta = (dx, dy, dz, dyaw), the
query's new centroid relative to the anchor's.  We ask it for "right_of" and "behind"
on a held-out scene and draw its samples (coloured by component) and component means.
"""

# %% setup
import numpy as np
import torch

from toolkit.models import load_models
from toolkit.planning import Problem, make_context, parts
from toolkit.viewer import PALETTE, Lesson
from toolkit.viewer.drawing import above_floor
from toolkit.world.tasks import make_task

with Lesson("06_mdn_prior", __doc__) as L:
    rel, disc = load_models()
    scene = make_task(L.args.seed)
    L.viewer.world(scene.world)
    keep = above_floor(scene.obs.points)
    L.viewer.cloud("cloud/scene", scene.obs.points[keep], scene.obs.labels[keep], keep=True)
    n = 100 if L.quick else 400
    for goal in ("right_of", "behind"):
        # %% the mixture for this goal
        scene.goal = (goal,)
        ctx = make_context(Problem.of(scene), seed=0)
        sampler = parts.MDNSampler(rel)
        la, mu, ls = sampler.mixture(ctx)
        comp = torch.multinomial(la.exp(), n, replacement=True, generator=ctx.gen)
        d = mu[comp] + torch.randn(n, 4, generator=ctx.gen) * ls[comp].exp()
        centres = (ctx.o_j + d[:, :3]).numpy()
        L.viewer.step(f"{n} samples of pi for {goal}(query {scene.query}, anchor {scene.anchor})")
        L.viewer.points(f"prior/{goal}/samples", centres, PALETTE[1 + comp.numpy() % 9], 0.01)
        L.viewer.points(f"prior/{goal}/means", (ctx.o_j + mu[:, :3]).numpy(), np.tile([0, 0, 0], (len(mu), 1)), 0.03)
        L.say(f"{goal}: weights " + ", ".join(f"{w:.2f}" for w in la.exp().tolist()))
        frac = float((d[:, 1] < 0).float().mean()) if goal == "right_of" else float((d[:, 0] > 0).float().mean())
        L.figure(f"{goal}: samples on the goal's side of the anchor (%)", 100 * frac)
