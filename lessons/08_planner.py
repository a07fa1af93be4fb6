"""Lesson 08: the planner, step by step (Algorithm 1).

The planner looks for delta = (dx, dy, dz, dyaw), where to put the query relative to the anchor's
centroid and how to turn it, so that the placed object looks physically realistic to the
discriminator f and satisfies the goal by the relation predictor p_rho.  It is the cross-entropy
method with rejection sampling: iteration 0 samples delta from the learned prior pi, later ones
from a Gaussian fitted to the best samples so far.  Step through the iterations below: the
coloured dots are the samples' centroids (green: low cost, red: high, grey: rejected), the blue
clouds are the elites, the magenta wireframe is the final placement.
"""

# %% setup: a task of novel objects, the shipped models, the planner's parts
# A task (world/tasks.py) is a sensed kitchen of novel objects (YCB scans by default) with a query, an anchor and a
# goal. The preset `full_lf100` is the paper's full model: the MDN prior samples, f judges
# realism with lambda_f = 100, p_rho judges the goal. Its sizes and thresholds are one
# PlannerSettings: B = 100 candidates a round, N_elite = 10, 3 iterations, eps_f = 0.5,
# eps_rho = 0.8, at most 20 rounds of rejection sampling in all.
import mujoco
import numpy as np

from toolkit.eval.judge import settle_plan
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import DEFAULT_PRESET, Problem, find_placement, parts
from toolkit.viewer import framing, spotlight
from toolkit.viewer.drawing import above_floor, show_final, show_iterations
from toolkit.world.predicates import outcome_text
from toolkit.world.sensing import Sensor
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--goal", default="right_of", help="comma-separated goal predicates")
    ap.add_argument("--preset", default=DEFAULT_PRESET, help="the planner's parts: a Table 1 preset (or ours: uniform)")


TRY_THIS = (
    "--preset uniform",
    "The uniform sampler replaces the prior: iteration 0's dots spread over the "
    "whole 70 x 70 cm box around the anchor, far fewer of them are feasible, and the plan needs more "
    "rounds of rejection sampling (the `draws` figure) to fill its batch.",
)

with Lesson("08_planner", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    task = make_task(L.args.seed, object_set=L.args.objects)
    with Sensor(task.world) as camera:  # the start page's picture: the task's objects lit up
        view = camera.observe(rgb=True)
    L.thumbnail(spotlight(view.rgb, view.seg, {task.query: (1.0, 0.9, 0.1), task.anchor: (0.1, 0.9, 1.0)}))
    task.goal = tuple(L.args.goal.split(","))
    names = {k: n.replace("_", " ") for k, n in enumerate(task.names, start=1)}
    L.viewer.world(task.world)
    L.viewer.task(names, task.query, task.anchor, task.goal)
    keep = above_floor(task.obs.points)
    L.viewer.cloud("cloud/scene", task.obs.points[keep], task.obs.labels[keep], 0.005, keep=True)
    preset = parts.preset(L.args.preset, rel, disc)
    problem = Problem.of(task)

    # %% Algorithm 1, iteration by iteration
    # Line 6 draws B deltas from the prior (line 8, in later iterations, from N(mu', Sigma')). Each
    # is scored in one batched call of each model (planning/planner.py, `score`):
    #
    #     c(delta) = lambda_f |1 - f(x_i (+) delta, Z')| + lambda_rho |p_rho(x_i (+) delta, x_j) - rho|   (Eq. 1)
    #
    # and kept only where f > eps_f (Eq. 3), p_rho of the goal > eps_rho (Eq. 4) and the camera
    # would see the placed query (Eq. 5). Rounds repeat until B samples are feasible or the draws
    # run out. The N_elite lowest-cost feasible ones refit the Gaussian (lines 15-17). Each
    # iteration is a step; its line says what the best sample's cost is made of.
    result = find_placement(problem, preset, seed=L.args.seed)
    lf, lr = preset.settings.lambda_f, preset.settings.lambda_rho
    for s, it in enumerate(result.iterations):
        show_iterations(L.viewer, problem, [it], first=s)
        k = int(np.argmin(it.cost))
        f, p = float(it.realism[k]), float(it.goal_prob[k])
        L.say(
            f"iteration {s}: {len(it.samples)} drawn, {int(it.feasible.sum())} feasible. Its best cost"
            f" {it.cost[k]:.3g} = {lf:g} x |1 - f| = {lf * abs(1 - f):.3g} (f {f:.2f}) + {lr:g} x |p_rho - 1| ="
            f" {lr * abs(1 - p):.3g} (goal probability {p:.2f}); the refitted Gaussian's spread"
            f" ({', '.join(f'{v:.2g}' for v in it.std)})"
        )

    # %% the answer: the best of the elites, re-scored
    # One score of f is noisy (it sees random subsamples of the query and of the scene), and the
    # lowest of hundreds of noisy costs is biased toward lucky draws. So the N_elite best feasible
    # candidates are scored again in 8 fresh contexts, and the best mean cost wins among those
    # whose mean goal probability still passes eps_rho: its cost is higher than the iterations'
    # best, because its f is a mean, not a lucky draw.
    show_final(L.viewer, problem, result, world=task.world)
    if result.found:
        L.say(
            f"result: cost {result.cost:.3g}, the mean over 8 fresh contexts: {lf:g} x |1 - f| ="
            f" {lf * abs(1 - result.realism):.3g} (mean f {result.realism:.2f}) + {lr:g} x |p_rho - 1| ="
            f" {lr * abs(1 - result.goal_prob):.3g} (mean goal probability {result.goal_prob:.2f}),"
            f" {len(result.iterations)} iterations"
        )
    else:
        L.say(f"result: {result.reason}")

    # %% does it hold in physics?
    # The judge moves the simulated query to the planned pose, runs 500 physics steps and asks the
    # ground-truth rules whether the goal holds and how far the object moved (eval/judge.py). The
    # step shows the kitchen as it settled.
    if result.found:
        out = settle_plan(task, result)
        L.viewer.step(f"after 500 physics steps: {outcome_text(out.goal_holds, out.moved)}", framing(result.placed))
        saved = task.world.data.qpos.copy()
        task.world.data.qpos[:] = out.qpos
        mujoco.mj_forward(task.world.model, task.world.data)
        L.viewer.world(task.world, "settled", keep=False)
        task.world.data.qpos[:] = saved
        mujoco.mj_forward(task.world.model, task.world.data)
        where = f"the {names[task.query]} settled {100 * out.moved:.1f} cm from the planned pose"
        L.say(f"{where}; the goal holds: {out.goal_holds}")
        L.figure("goal holds after 500 physics steps", out.goal_holds)
        L.figure("object moved after placement (cm)", 100 * out.moved)
    L.figure("draws (rounds of B samples)", sum(int(np.ceil(len(it.samples) / 100)) for it in result.iterations))
    L.figure("plan time (s)", result.seconds)
