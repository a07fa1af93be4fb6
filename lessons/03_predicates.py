"""Lesson 03: predicates, ground truth against the rule baseline.

A goal is a set of predicates rho_ij between the query i and the anchor j: left_of, right_of,
in_front_of, behind (as the robot sees them: left is +y, in front is nearer the robot), above,
below, near (within 5 cm), touching, centered, aligned.  Ground truth comes from the simulator's
exact state: the meshes' boxes and MuJoCo's exact surface distances.  The paper's rule baseline
applies the same kind of rules to what the camera saw, the segmented clouds, and that is where
it fails: a cloud misses an object's far side, so its box is short, and two clouds that touch
show a gap.  We list where the two disagree and show those pairs.
"""

# %% setup
import numpy as np

from toolkit.lesson import Lesson
from toolkit.viewer import framing, spotlight
from toolkit.viewer.drawing import above_floor
from toolkit.world import predicates as P
from toolkit.world import scene as W
from toolkit.world import sensing


def extra(ap):
    ap.add_argument("--no-noise", action="store_true", help="a perfect depth sensor")


TRY_THIS = (
    "--no-noise",
    "A perfect depth sensor: the baseline's direction errors stay (a cloud still "
    "misses the far side), while the touching and near errors at the boundary change.",
)

with Lesson("03_predicates", __doc__, extra=extra, try_this=TRY_THIS) as L:
    world = W.world_with_stack(L.args.seed)  # the first scene from --seed on with a stack
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=not L.args.no_noise, rng=np.random.default_rng(0))
    L.viewer.mark("the query of a pair (cloud)", (1.0, 0.9, 0.0))
    L.viewer.mark("the anchor of a pair (cloud)", (0.0, 0.9, 0.9))
    L.viewer.world(world)
    pairs = P.visible_pairs(obs.labels, world.n_objects)

    # %% both rule sets on every visible ordered pair
    # One function (world/predicates.py, `relations`) turns two boxes, two centres and a surface
    # gap into the ten booleans; it is fed the exact meshes (ground truth) or the clouds (baseline).
    gt = P.ground_truth(world, pairs)
    base = P.baseline({k: obs.object_cloud(k) for k in range(1, world.n_objects + 1)}, pairs)
    L.viewer.step("the whole cloud: every visible pair and what holds by ground truth")
    for (i, j), row in zip(pairs, gt):
        true = [p for p, v in zip(P.PREDICATES, row) if v]
        if true:
            L.say(f"  {i}->{j}: {', '.join(true)}")

    # %% the pairs where they disagree
    # Each step frames one pair: the query's cloud in yellow, the anchor's in cyan.
    wrong = [(n, p) for n in range(len(pairs)) for p in range(9) if gt[n, p] != base[n, p]]
    if wrong:  # the start page's picture: the first pair they disagree on, query yellow and anchor cyan
        with sensing.Sensor(world) as s:
            seen = s.observe(rgb=True)
        i, j = pairs[wrong[0][0]]
        L.thumbnail(spotlight(seen.rgb, seen.seg, {i: (1.0, 0.9, 0.1), j: (0.1, 0.9, 1.0)}))
    keep = above_floor(obs.points)
    L.viewer.cloud("cloud/scene", obs.points[keep], obs.labels[keep])
    for n, p in wrong[: L.sizes.wrong_pairs_shown]:
        i, j = pairs[n]
        both = np.r_[obs.object_cloud(i), obs.object_cloud(j)]
        L.viewer.step(f"{P.PREDICATES[p]}({i},{j}): truth {bool(gt[n, p])}, baseline {bool(base[n, p])}", framing(both))
        L.say(f"disagree on {P.PREDICATES[p]}({i}, {j}): truth {bool(gt[n, p])}, baseline {bool(base[n, p])}")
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
