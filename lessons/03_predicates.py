"""Lesson 03: predicates, ground truth against the rule baseline.

Ground truth comes from the simulator's exact state (meshes, poses, exact surface
distances); the paper's rule baseline sees only the segmented point clouds.  We list
where they disagree and show those pairs.
"""

# %% setup
import numpy as np

from toolkit.viewer import Lesson
from toolkit.viewer.drawing import above_floor
from toolkit.world import predicates as P
from toolkit.world import scene as W
from toolkit.world import sensing

with Lesson("03_predicates", __doc__) as L:
    world = W.random_world(L.args.seed)
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    L.viewer.world(world)
    pairs = P.visible_pairs(obs.labels, world.n_objects)

    # %% both rule sets on every visible ordered pair
    gt = P.ground_truth(world, pairs)
    base = P.baseline({k: obs.object_cloud(k) for k in range(1, world.n_objects + 1)}, pairs)
    for (i, j), row in zip(pairs, gt):
        true = [p for p, v in zip(P.PREDICATES, row) if v]
        if true:
            L.say(f"  {i}->{j}: {', '.join(true)}")

    # %% the pairs where they disagree
    wrong = [(n, p) for n in range(len(pairs)) for p in range(9) if gt[n, p] != base[n, p]]
    L.viewer.step("the whole cloud")
    keep = above_floor(obs.points)
    L.viewer.cloud("cloud/scene", obs.points[keep], obs.labels[keep])
    for n, p in wrong[: 3 if L.quick else 12]:
        i, j = pairs[n]
        L.say(f"disagree on {P.PREDICATES[p]}({i}, {j}): truth {bool(gt[n, p])}, baseline {bool(base[n, p])}")
        L.viewer.step(f"{P.PREDICATES[p]}({i},{j}): truth {bool(gt[n, p])}, baseline {bool(base[n, p])}")
        L.viewer.points(
            f"disagree/{n}_{p}/query",
            obs.object_cloud(i),
            np.tile([1.0, 0.9, 0.0], (len(obs.object_cloud(i)), 1)),
            0.01,
        )
        L.viewer.points(
            f"disagree/{n}_{p}/anchor",
            obs.object_cloud(j),
            np.tile([0.0, 0.9, 0.9], (len(obs.object_cloud(j)), 1)),
            0.01,
        )
    agree = float((gt[:, :9] == base[:, :9]).all(1).mean()) if len(pairs) else float("nan")
    L.figure("pairs", len(pairs))
    L.figure("pairs where the baseline gets all nine right (%)", 100 * agree)
