"""Lesson 09: ablations, Table 1's rows side by side.

The planner is made of swappable parts, and Table 1 of the paper swaps them: the full model
(lambda_f = 100 and 1), no discriminator (lambda_f = 0, no Eq. 3), the prior's component means
only, and the MDN density as the realism score.  In the paper, without the discriminator the
planner finds poses the relation predictor likes that are not physically realistic (3 of 100
successful).  Here p_rho has learned that a directional relation asks for the same surface, so
most of those poses still stand; the rows part on f's judgement ("found realistic").  Every
row is judged by the shipped discriminator and by physics (500 steps, eval/judge.py).
"""

# %% setup: the presets, each a planner made of parts
# `parts.preset(name, rel, disc)` (planning/parts.py) returns the sampler, the realism scorer,
# the predicate scorer and the planner's settings of one row; a last row (ours) plans with the
# full model and the discriminator trained with edge negatives too.
import sys

import numpy as np
from tqdm import tqdm

from toolkit.eval.judge import judge
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import PRESETS, Problem, find_placement, parts
from toolkit.viewer import PALETTE, framing
from toolkit.world import seeds
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--presets", default=",".join(PRESETS) + ",full_lf100_edge_f", help="comma-separated rows")
    ap.add_argument("--scenes", type=int, default=None, help="tasks to plan (default 4; 2 in quick mode)")


TRY_THIS = (
    "--presets full_lf100,no_discriminator --scenes 8",
    "Only the full model and the planner without the "
    "discriminator, on more tasks: their success stays close, but without f far fewer placements are "
    "judged realistic, and the ones that fall or sink are among them.",
)

with Lesson("09_ablations", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    _, disc_edge = load_models(discriminator="discriminator_edge.pt")
    n = min(L.args.scenes or 4, 2 if L.quick else 100)
    presets = {}
    for p in L.args.presets.split(","):
        presets[p] = (
            parts.preset("full_lf100", rel, disc_edge) if p == "full_lf100_edge_f" else parts.preset(p, rel, disc)
        )

    # %% every preset on the same tasks
    # Each row plans the same task with the same seed; the first task's placements are all drawn
    # in one step, a colour per preset, so the differences can be seen at a glance.
    rows = {p: [] for p in presets}
    first = {}
    for s in tqdm(range(n), desc="tasks", file=sys.stderr):
        task = make_task(seeds.LESSON09_TASKS + L.args.seed * 100 + s)
        if s == 0:
            anchor = task.obs.points[task.obs.labels == task.anchor]
            L.viewer.world(task.world)
            L.viewer.task(dict(enumerate(task.names, start=1)), task.query, task.anchor, task.goal)
        for p, preset in presets.items():
            res = find_placement(Problem.of(task), preset, seed=s)
            j = judge(task, res, rel, disc)
            rows[p].append(j)
            if s == 0 and res.found:
                first[p] = (res.placed, j)
    placed = [x for x, _ in first.values()]
    L.viewer.step("the first task: where each preset puts the query", framing(np.concatenate(placed + [anchor])))
    for k, (p, (x, j)) in enumerate(first.items()):
        L.viewer.points(f"ablation/{p}", x, np.tile(PALETTE[1 + k % 9], (len(x), 1)), 0.011)
        L.viewer.mark(f"{p}'s placement", PALETTE[1 + k % 9])
        L.say(f"{p}: f {j['realism']:.2f}, moved {100 * j['moved']:.1f} cm, successful {j['successful']}")

    # %% the table
    # Table 1's four columns, as fractions of these tasks (`eval table1` runs 100).
    keys = ("found_predicates", "found_realistic", "successful", "stable")
    table = [[p] + [float(np.mean([r[k] for r in rows[p]])) for k in keys] for p in presets]
    L.viewer.step(f"Table 1 on {n} tasks")
    L.table(f"Table 1's columns on {n} tasks", ["preset", *keys], table)
    for p, *vals in table:
        L.figure(f"{p} successful", vals[2])
