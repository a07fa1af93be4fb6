"""Lesson 05: the relation predictor p_rho(x_i, x_j).

p_rho reads two object clouds and says which of the ten predicates hold between them.  Both
clouds go through the shared PointNet++ encoder e, in the anchor's frame (minus its centroid
o_j); an MLP on [e(x_i), e(x_j), g] gives ten probabilities, where g is 20 numbers of the two
clouds' geometry: their closest distance (in 5 cm and in 5 mm units), how many of each cloud's
points lie within 5, 10 and 20 mm of the other, their box separations, the centroid offset and
the direction of the closest pair (our addition, `models/networks.py`, `pair_features`: two
global embeddings resolve a gap of millimetres poorly):

    rho_hat = sigmoid(MLP([e(x_i - o_j), e(x_j - o_j), g(x_i, x_j)]))

It is trained with BCE on the scenes' own pairs, and on pairs whose query cloud is moved
elsewhere as the planner will move it (our addition: models/batches.py, `moved_batch`); the MLP
is then trained again, longer, on the frozen encoder (`train head`).  The encoder reads 128
points of a cloud, about half of what the camera gives an object (a median of 234), so a seen
pair's answer is the mean of p_rho over 8 random subsamples of its two clouds, and over both
orders of the pair (p_rho on (x_j, x_i) says "right of" where (x_i, x_j) says "left of"): one
subsample can miss the few points where two objects touch, and the mean misses them less often.
We compare its predictions and the rule baseline's with the ground truth on a held-out scene,
then look at why touching is the hardest of the ten: what the camera shows of a gap.
"""

# %% setup: a held-out scene, sensed with noise
# Scene seeds from 5,000 on were never used by the training data (seed 1's scenes).
import numpy as np
import torch

from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.viewer import framing
from toolkit.viewer.drawing import above_floor
from toolkit.world import predicates as P
from toolkit.world import scene as W
from toolkit.world import seeds, sensing


def extra(ap):
    ap.add_argument("--threshold", type=float, default=0.5, help="p_rho's decision threshold")


TRY_THIS = (
    "--threshold 0.2",
    "A lower decision threshold: p_rho says yes more often, so its misses turn into "
    "false positives; watch near and aligned, whose probabilities sit closest to the boundary.",
)

with Lesson("05_relation_predictor", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, _ = load_models()
    world = W.world_with_stack(seeds.LESSON05_WORLDS + L.args.seed)  # a cluttered scene with a stack
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    truth = P.ground_truth(world, pairs)
    L.viewer.world(world)
    L.viewer.mark("the query of a pair (cloud)", (1.0, 0.9, 0.0))
    L.viewer.mark("the anchor of a pair (cloud)", (0.0, 0.9, 0.9))

    # %% learned predictions for every ordered pair
    # 128 points of each cloud (a random subsample), in the anchor's frame. A cloud holds about twice
    # that, so each pair is scored on 8 subsamples, and in both orders: "i left of j" is "j right of
    # i", so p_rho's answer for (j, i) is read back through the converse predicates. The 16 answers
    # are averaged (RelationPrior.seen_relations, config.RELATION_DRAWS).
    g = torch.Generator().manual_seed(0)
    clouds = [(torch.as_tensor(obs.object_cloud(i)), torch.as_tensor(obs.object_cloud(j))) for i, j in pairs]
    prob = rel.seen_relations(clouds, g).numpy()
    learned = prob > L.args.threshold
    rules = P.baseline({k: obs.object_cloud(k) for k in range(1, world.n_objects + 1)}, pairs)

    # %% the pairs, with what each of them says
    # Each step frames one pair; its narration lists the predicates true by the ground truth, and
    # where p_rho or the rules disagree. The pairs shown first are those where one of them errs.
    L.viewer.step("the scene's cloud")
    keep = above_floor(obs.points)
    L.viewer.cloud("cloud/scene", obs.points[keep], obs.labels[keep], keep=True)
    err = (learned[:, :9] != truth[:, :9]).any(1) | (rules[:, :9] != truth[:, :9]).any(1)
    order = sorted(range(len(pairs)), key=lambda n: (not err[n], n))[: L.sizes.pairs_shown]
    for n in order:
        i, j = pairs[n]
        name = lambda k: world.spec.objects[k - 1].name.replace("_", " ")  # noqa: E731
        L.viewer.step(f"{name(i)} ({i}) and {name(j)} ({j})", framing(np.r_[obs.object_cloud(i), obs.object_cloud(j)]))
        L.viewer.points(
            f"pairs/{n}/query", obs.object_cloud(i), np.tile([1.0, 0.9, 0.0], (len(obs.object_cloud(i)), 1)), 0.01
        )
        L.viewer.points(
            f"pairs/{n}/anchor", obs.object_cloud(j), np.tile([0.0, 0.9, 0.9], (len(obs.object_cloud(j)), 1)), 0.01
        )
        true = [p for p, v in zip(P.PREDICATES, truth[n]) if v]
        L.say(f"truth: {', '.join(true) or 'none of the ten'}")
        for who, pred in (("p_rho", learned), ("rules", rules)):
            wrong = [
                f"{P.PREDICATES[p]} ({'said yes' if pred[n, p] else 'missed'})"
                for p in range(9)
                if pred[n, p] != truth[n, p]
            ]
            L.say(f"{who}: " + ("all nine right" if not wrong else "wrong on " + ", ".join(wrong)))
    for name_, pred in (("learned", learned), ("rules", rules)):
        L.say(f"{name_}: {int((pred[:, :9] != truth[:, :9]).sum())} wrong predicate values of {9 * len(pairs)}")

    # %% the learned model against the rules, predicate by predicate
    # In clutter the rules fail where clouds mislead them: a cloud that misses an object's far
    # side, two touching objects whose clouds show a gap, a stacked object's hidden base.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 2.8))
    xs = np.arange(9)
    for k, (name_, pred) in enumerate((("learned p_rho", learned), ("rule baseline", rules))):
        ax.bar(xs + (k - 0.5) * 0.38, (pred[:, :9] != truth[:, :9]).sum(0), 0.38, label=name_, color=f"C{k}")
    ax.set_xticks(xs, [p.replace("_", " ") for p in P.PREDICATES[:9]], rotation=30, fontsize=8)
    ax.set_ylabel(f"wrong, of {len(pairs)} pairs"), ax.legend(fontsize=8), ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(L.path("errors.png"), dpi=100)
    plt.close(fig)
    L.image("wrong answers per predicate on this scene: the learned model against the rules", L.path("errors.png"))
    L.figure("learned: pairs with all nine right (%)", 100 * float((learned[:, :9] == truth[:, :9]).all(1).mean()))
    L.figure("rules: pairs with all nine right (%)", 100 * float((rules[:, :9] == truth[:, :9]).all(1).mean()))

    # %% why touching is the hard one: what the camera shows of a gap
    # Touching means a surface gap under 2 mm, but the seen clouds of two touching objects stand a
    # few millimetres apart (the camera samples each surface every few millimetres), more where they
    # meet behind or under what is seen; objects a centimetre apart look much the same. Each dot is
    # an ordered pair of this scene and of a few more held-out ones: the closest distance between
    # its two clouds against p_rho's touching probability. `python -m toolkit eval table2` counts
    # the errors in these bands over 3,000 held-out pairs.
    from toolkit.models.metrics import seen_gap

    k = P.PREDICATES.index("touching")
    gaps, p_touch, t_touch = [], [], []
    for n in range(L.sizes.touching_scenes):
        w = world if n == 0 else W.world_with_stack(seeds.LESSON05_WORLDS + L.args.seed + 100 * n)
        with sensing.Sensor(w) as s:
            o = s.observe(noise=True, rng=np.random.default_rng(n))
        ps = P.visible_pairs(o.labels, w.n_objects)
        cs = [(torch.as_tensor(o.object_cloud(i)), torch.as_tensor(o.object_cloud(j))) for i, j in ps]
        gaps += [1000 * seen_gap(a, b) for a, b in cs]
        p_touch += list(rel.seen_relations(cs, g).numpy()[:, k])
        t_touch += list(P.ground_truth(w, ps)[:, k] > 0.5)
    gaps, p_touch, t_touch = np.array(gaps), np.array(p_touch), np.array(t_touch)
    fig, ax = plt.subplots(figsize=(7, 2.8))
    for yes, colour, label in ((True, "C3", "touching (ground truth)"), (False, "C0", "not touching")):
        ax.scatter(np.maximum(gaps[t_touch == yes], 1), p_touch[t_touch == yes], s=14, color=colour, label=label)
    ax.axhline(L.args.threshold, color="0.5", lw=1, ls="--")
    ax.axvspan(5, 20, color="0.9", zorder=0)
    ax.set_xscale("log"), ax.set_xlabel("closest distance between the two seen clouds (mm)")
    ax.set_ylabel("p_rho: touching"), ax.legend(fontsize=8), ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(L.path("touching.png"), dpi=100)
    plt.close(fig)
    L.image(
        f"touching against the seen gap, {len(gaps)} pairs of {L.sizes.touching_scenes} scenes: the grey band (5-20 mm)"
        " holds touching pairs and pairs a little apart alike; the dashed line is the decision threshold",
        L.path("touching.png"),
    )
    wrong = (p_touch > L.args.threshold) != t_touch
    L.figure("touching: pairs p_rho gets wrong", f"{int(wrong.sum())} of {len(gaps)}")
