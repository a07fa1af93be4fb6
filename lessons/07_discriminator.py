"""Lesson 07: the scene discriminator f(x_i (+) delta, Z').

f is what makes a placement physically plausible.  It looks at the 0.5 m region of the scene
around a candidate centroid, with the query's points flagged, and says how realistic (stable) the
placement looks, in [0, 1]:

    Z' = T(Z, x_i (+) delta),   f = sigmoid(PointNet++([x_i (+) delta, region of Z']))

It is trained on real placements (1) against the same objects shifted 2-15 cm (0).  We score a grid of placements of
the query around the anchor (a realism map), with and without the scene points the placed
query would hide from the camera, and show what the shifted negatives of its training look
like: the paper's (moved 2-15 cm in a random direction) and ours (moved just past the edge of
what holds them up).
"""

# %% setup
import numpy as np
import torch

from toolkit import config as C
from toolkit.lesson import Lesson
from toolkit.models import batches as X
from toolkit.models import load_models
from toolkit.planning import Problem, make_context, parts, place
from toolkit.viewer import framing, score_colors
from toolkit.world.occlusion import hidden_by
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--discriminator", default=None, help="another discriminator file, e.g. discriminator_edge.pt")


TRY_THIS = (
    "--discriminator discriminator_edge.pt",
    "The discriminator trained with edge negatives too: the map "
    "turns red where a placement would hang over the counter's edge or the drawer's, and the placements "
    "past the edge score near 0.",
)

with Lesson("07_discriminator", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models(discriminator=L.args.discriminator)
    L.viewer.mark("f", "#e61a1a|#1ae61a|0 (unrealistic),1 (realistic)", "bar")
    scene = make_task(L.args.seed, object_set=L.args.objects)
    L.viewer.world(scene.world)
    ctx = make_context(Problem.of(scene), seed=0)
    f = parts.DiscriminatorScore(disc)

    # %% a grid of placements around the anchor, at the query's current height
    # Each grid point is one delta (no turn); the dot at the query's placed centroid is coloured by
    # f. All of them are scored in batches of 100, as the planner scores its candidates.
    n = L.sizes.score_grid
    g = np.linspace(-0.3, 0.3, n)
    dz = float(ctx.query.mean(0)[2] - ctx.o_j[2])
    deltas = torch.tensor([[x, y, dz, 0.0] for x in g for y in g], dtype=torch.float32)

    def realism_map(part):
        return torch.cat(
            [
                part(ctx, place(ctx.query, ctx.o_j, deltas[k : k + 100]), deltas[k : k + 100])
                for k in range(0, len(deltas), 100)
            ]
        ).numpy()

    scores = realism_map(f)
    L.viewer.step(
        f"realism map: {len(deltas)} placements of the query around the anchor, coloured by f",
        framing((ctx.o_j + deltas[:, :3]).numpy()),
    )
    L.viewer.points("realism/map", (ctx.o_j + deltas[:, :3]).numpy(), score_colors(scores), 0.02)

    # %% ours: f leaves out the scene points the placed query would hide from the camera
    # T(Z, x_i (+) delta) keeps the scene as it was seen, so wherever the query goes the counter under it
    # and its shadow are still there, as no real scene has them; f learned to reject moved objects by them.
    # DiscriminatorScore hides them (world/occlusion.py); hide=False scores the scene as it was seen.
    scores_seen = realism_map(parts.DiscriminatorScore(disc, hide=False))
    k = int(np.argmax(scores - scores_seen))  # where hiding matters most
    one = deltas[k : k + 1]
    hidden = hidden_by(scene.obs.camera, place(ctx.query, ctx.o_j, one), ctx.scene_rest)[0]
    L.viewer.step(
        f"one placement: the {int(hidden.sum())} scene points it would hide (magenta) are left out of f's view"
    )
    L.viewer.points(
        "realism/hidden", ctx.scene_rest[hidden].numpy(), np.tile([[1.0, 0.0, 1.0]], (int(hidden.sum()), 1)), 0.012
    )
    L.viewer.points(
        "realism/placed",
        place(ctx.query, ctx.o_j, one)[0].numpy(),
        np.tile(score_colors(scores[k : k + 1]), (ctx.query.shape[0], 1)),
        0.008,
    )
    L.say(f"at that placement f is {scores[k]:.2f} with them hidden, {scores_seen[k]:.2f} as seen")
    L.figure("mean f over the map, hidden points left out", float(scores.mean()))
    L.figure("mean f over the map, the scene as seen", float(scores_seen.mean()))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8.5, 4))
    for ax, sc_, title in (
        (axes[0], scores, "hidden points left out (default)"),
        (axes[1], scores_seen, "the scene as seen"),
    ):
        im = ax.imshow(
            sc_.reshape(n, n).T, origin="lower", extent=(-0.3, 0.3, -0.3, 0.3), vmin=0, vmax=1, cmap="RdYlGn"
        )
        ax.set_xlabel("dx (m, away from the robot)"), ax.set_title(title, fontsize=9)
    axes[0].set_ylabel("dy (m, robot's left)"), fig.colorbar(im, ax=axes, label="f")
    fig.savefig(L.path("realism_map.png"), dpi=90), plt.close(fig)
    L.image("f over the grid, with the hidden points left out (left) and as seen (right)", L.path("realism_map.png"))
    L.thumbnail(L.path("realism_map.png"))

    # %% the real placement against shifted negatives (2-15 cm in random directions)
    real = torch.tensor([[*(ctx.query.mean(0) - ctx.o_j).tolist(), 0.0]])
    u = torch.randn(8, 3, generator=ctx.gen)
    shift = u / u.norm(dim=1, keepdim=True) * torch.linspace(*C.NEG_SHIFT, 8)[:, None]
    neg = torch.cat([real[:, :3] + shift, torch.zeros(8, 1)], 1)
    both = torch.cat([real, neg])
    s_both = f(ctx, place(ctx.query, ctx.o_j, both), both).numpy()
    L.viewer.step("the real placement (first) and eight shifted negatives")
    moved = place(ctx.query, ctx.o_j, both).numpy()
    for k in range(len(both)):
        L.viewer.points(
            f"realism/negatives/{k}", moved[k], np.tile(score_colors(s_both[k : k + 1]), (moved.shape[1], 1)), 0.008
        )
    L.say("scores: real " + f"{s_both[0]:.2f}; shifted " + ", ".join(f"{v:.2f}" for v in s_both[1:]))
    L.figure("f at the real placement", float(s_both[0]))
    L.figure("mean f of the shifted negatives", float(s_both[1:].mean()))

    # %% ours: negatives moved just past the edge of their support (the counter's, the drawer's)
    sc = X.Scene(
        None,
        None,
        {},
        None,
        None,  # edge_shift needs only the query's hull and the kitchen
        hulls={scene.query: torch.as_tensor(scene.world.object_hull(scene.query), dtype=torch.float32)},
        drawer_open=scene.world.spec.drawer_open,
        big_box=scene.world.spec.big_box,
    )
    shifts = [X.edge_shift(sc, scene.query, ctx.gen) for _ in range(6)]
    if shifts[0] is None:
        L.say("the query stands on a stack, not on the kitchen: it has no edge negatives")
    else:
        edge = torch.stack([torch.cat([real[0, :3] + s, torch.zeros(1)]) for s in shifts])
        s_edge = f(ctx, place(ctx.query, ctx.o_j, edge), edge).numpy()
        L.viewer.step(
            f"six placements with the query's centre {100 * X.EDGE_PAST[0]:.1f}-{100 * X.EDGE_PAST[1]:.0f} cm"
            " past its support's edge"
        )
        moved = place(ctx.query, ctx.o_j, edge).numpy()
        for k in range(len(edge)):
            L.viewer.points(
                f"realism/edge/{k}", moved[k], np.tile(score_colors(s_edge[k : k + 1]), (moved.shape[1], 1)), 0.008
            )
        L.say("scores past the edge: " + ", ".join(f"{v:.2f}" for v in s_edge))
        L.figure("mean f past the edge", float(s_edge.mean()))
        # the same placements, judged by a discriminator trained with such negatives too (ours:
        # `train discriminator --edge-negatives`); swap it into the planner with parts.DiscriminatorScore
        _, disc_edge = load_models(discriminator="discriminator_edge.pt")
        s_trained = parts.DiscriminatorScore(disc_edge)(ctx, place(ctx.query, ctx.o_j, edge), edge).numpy()
        s_real = parts.DiscriminatorScore(disc_edge)(ctx, place(ctx.query, ctx.o_j, real), real).numpy()
        L.say(
            f"trained with edge negatives: real {s_real[0]:.2f}; past the edge "
            + ", ".join(f"{v:.2f}" for v in s_trained)
        )
        L.figure("mean f past the edge, edge-trained discriminator", float(s_trained.mean()))
