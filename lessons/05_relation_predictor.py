"""Lesson 05: the relation predictor p_rho(x_i, x_j).

Both object clouds go through the shared PointNet++ encoder e (in the anchor's frame);
an MLP on [h_i, h_j, gap] gives ten predicate probabilities, where gap is the clouds' closest
distance (our addition: two global embeddings resolve a 5 cm gap poorly).  Besides the scenes'
own pairs it is trained on pairs whose query cloud is moved elsewhere, as the planner will move
it, labelled from the moved object's hull (our addition: models.batches.moved_batch).  We compare its
predictions with the ground truth on a held-out scene, then swap in the rule baseline.
"""

# %% setup
import numpy as np
import torch

from toolkit.models import load_models
from toolkit.models.networks import resample
from toolkit.viewer import Lesson
from toolkit.viewer.drawing import above_floor
from toolkit.world import predicates as P
from toolkit.world import scene as W
from toolkit.world import sensing

with Lesson("05_relation_predictor", __doc__) as L:
    rel, _ = load_models()
    world = W.random_world(5_000 + L.args.seed)  # a scene seed the training data never used
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    truth = P.ground_truth(world, pairs)
    L.viewer.world(world)

    # %% learned predictions for every ordered pair
    g = torch.Generator().manual_seed(0)
    learned = []
    with torch.no_grad():
        for i, j in pairs:
            xi, xj = torch.as_tensor(obs.object_cloud(i)), torch.as_tensor(obs.object_cloud(j))
            oj = xj.mean(0)
            p = torch.sigmoid(rel.relations((resample(xi, 128, g) - oj)[None], (resample(xj, 128, g) - oj)[None]))
            learned.append(p[0].numpy() > 0.5)
    learned = np.array(learned).reshape(-1, 10)
    rules = P.baseline({k: obs.object_cloud(k) for k in range(1, world.n_objects + 1)}, pairs)

    # %% where each gets it wrong
    L.viewer.step("scene cloud")
    keep = above_floor(obs.points)
    L.viewer.cloud("cloud/scene", obs.points[keep], obs.labels[keep])
    for name, pred in (("learned", learned), ("rules", rules)):
        wrong = [(n, p) for n in range(len(pairs)) for p in range(9) if pred[n, p] != truth[n, p]]
        L.say(f"{name}: {len(wrong)} wrong predicate values of {9 * len(pairs)}")
        for n, p in wrong[:5]:
            L.say(f"   {P.PREDICATES[p]}{pairs[n]}: truth {bool(truth[n, p])}, {name} {bool(pred[n, p])}")
    L.figure("learned: pairs with all nine right (%)", 100 * float((learned[:, :9] == truth[:, :9]).all(1).mean()))
    L.figure("rules: pairs with all nine right (%)", 100 * float((rules[:, :9] == truth[:, :9]).all(1).mean()))
