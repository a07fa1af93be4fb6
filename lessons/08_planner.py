"""Lesson 08: the planner, step by step (Algorithm 1).

Iteration 0 draws B = 100 deltas from the prior; rejection sampling keeps those the
discriminator finds realistic, the relation predictor finds on-goal, and the camera can
see; the lowest-cost N_elite refit a Gaussian that the next iteration samples.  Each
iteration is a step: samples coloured by cost (grey: rejected), elites in yellow, then
the final placement, which we then test by physics.
"""
# %% setup
import numpy as np

from toolkit import eval_planner as E, evaluate, parts
from toolkit.lesson import Lesson
from toolkit.placement import teleport_and_settle
from toolkit.plan_cli import show_plan
from toolkit.planner import find_placement


def extra(ap):
    ap.add_argument("--goal", default="right_of")


with Lesson("08_planner", __doc__, extra=extra) as L:
    rel, disc = evaluate.load_models()
    scene = E.eval_scene(L.args.seed)
    scene.goal = tuple(L.args.goal.split(","))
    L.viewer.world(scene.world)
    keep = scene.obs.points[:, 2] > -0.3
    L.viewer.cloud("cloud/scene", scene.obs.points[keep], scene.obs.labels[keep], 0.005, keep=True)

    # %% plan with the full model (lambda_f = 100)
    result = find_placement(scene.problem, parts.preset("full_lf100", rel, disc), seed=L.args.seed)
    for s, it in enumerate(result.iterations):
        L.say(f"iteration {s}: {len(it.samples)} drawn, {int(it.feasible.sum())} feasible, "
              f"best cost {np.min(it.cost):.3f}")
    show_plan(L.viewer, scene.problem, result)
    L.say(f"result: {result.reason}; cost {result.cost:.3f}, f {result.realism:.2f}, goal p {result.goal_prob:.2f}")

    # %% does it hold in physics? Move the object there and run 500 steps
    if result.found:
        out = teleport_and_settle(scene.world, scene.query, scene.anchor, scene.goal, result.delta,
                                  result.o_j, result.query_centroid)
        L.figure("goal holds after 500 physics steps", out.goal_holds)
        L.figure("object moved after placement (cm)", 100 * out.moved)
    L.figure("plan time (s)", result.seconds)
