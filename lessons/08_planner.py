"""Lesson 08: the planner, step by step (Algorithm 1).

Iteration 0 draws B = 100 deltas from the prior; rejection sampling keeps those the
discriminator finds realistic, the relation predictor finds on-goal, and the camera can
see; the lowest-cost N_elite refit a Gaussian that the next iteration samples.  Each
iteration is a step: samples coloured by cost (grey: rejected), elites in yellow, then
the final placement, which we then test by physics.
"""

# %% setup
import numpy as np

from toolkit.eval.judge import settle_plan
from toolkit.models import load_models
from toolkit.planning import Problem, find_placement, parts
from toolkit.viewer import Lesson, show_plan
from toolkit.viewer.drawing import above_floor
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--goal", default="right_of")


with Lesson("08_planner", __doc__, extra=extra) as L:
    rel, disc = load_models()
    scene = make_task(L.args.seed)
    scene.goal = tuple(L.args.goal.split(","))
    L.viewer.world(scene.world)
    keep = above_floor(scene.obs.points)
    L.viewer.cloud("cloud/scene", scene.obs.points[keep], scene.obs.labels[keep], 0.005, keep=True)

    # %% plan with the full model (lambda_f = 100)
    problem = Problem.of(scene)
    result = find_placement(problem, parts.preset("full_lf100", rel, disc), seed=L.args.seed)
    for s, it in enumerate(result.iterations):
        L.say(
            f"iteration {s}: {len(it.samples)} drawn, {int(it.feasible.sum())} feasible, "
            f"best cost {np.min(it.cost):.3f}"
        )
    show_plan(L.viewer, problem, result)
    L.say(f"result: {result.reason}; cost {result.cost:.3f}, f {result.realism:.2f}, goal p {result.goal_prob:.2f}")

    # %% does it hold in physics? Move the object there and run 500 steps
    if result.found:
        out = settle_plan(scene, result)
        L.figure("goal holds after 500 physics steps", out.goal_holds)
        L.figure("object moved after placement (cm)", 100 * out.moved)
    L.figure("plan time (s)", result.seconds)
