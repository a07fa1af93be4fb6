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

from toolkit.eval.judge import judge, outcome
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import PRESETS, Problem, find_placement, parts
from toolkit.viewer import PALETTE, framing
from toolkit.world import seeds
from toolkit.world.tasks import make_task

FULL = "full_lf100"  # the row the others are compared with


def extra(ap):
    ap.add_argument("--presets", default=",".join(PRESETS) + ",full_lf100_edge_f", help="comma-separated rows")
    ap.add_argument("--scenes", type=int, default=None, help="tasks to plan (default 100, as Table 1; 3 in quick mode)")


TRY_THIS = (
    "--presets full_lf100,no_discriminator",
    "Only the full model and the planner without the "
    "discriminator: their success stays close, but without f far fewer placements are "
    "judged realistic, and the ones that fall or sink are among them.",
)


def beyond_noise(table, se, keys) -> str:
    """Which rows differ from the full model by more than twice their combined standard error."""
    full = next(r for r in table if r[0] == FULL)
    found = []
    for row in table:
        for c, k in enumerate(keys, start=1):
            gap, noise = row[c] - full[c], np.hypot(se[row[0]][c - 1], se[FULL][c - 1])
            if row[0] != FULL and abs(gap) > 2 * noise:
                found.append(f"{row[0]} {k} {gap:+.2f} (noise {noise:.2f})")
    if not found:
        return f"No row differs from {FULL} by more than twice the noise on these tasks: run more (--scenes)."
    return f"Beyond twice the noise, against {FULL}: " + "; ".join(found)


with Lesson("09_ablations", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    _, disc_edge = load_models(discriminator="discriminator_edge.pt")
    n = min(L.args.scenes or 100, 3 if L.quick else 1000)
    presets = {}
    for p in L.args.presets.split(","):
        presets[p] = (
            parts.preset("full_lf100", rel, disc_edge) if p == "full_lf100_edge_f" else parts.preset(p, rel, disc)
        )

    # %% every preset on the same tasks
    # Each row plans the same task with the same seed, and physics judges each placement.
    rows = {p: [] for p in presets}
    shown = None  # the first task where the full model succeeds and an ablation does not
    all_fail = []  # the tasks where every row fails
    for s in tqdm(range(n), desc="tasks", file=sys.stderr):
        task = make_task(seeds.LESSON09_TASKS + L.args.seed * 100 + s, object_set=L.args.objects)
        plans = {p: find_placement(Problem.of(task), preset, seed=s) for p, preset in presets.items()}
        judged = {p: judge(task, plans[p], rel, disc) for p in presets}
        for p in presets:
            rows[p].append(judged[p])
        if s == 0:
            first = (s, task, plans, judged)  # drawn where no task parts the rows
        wins = judged[FULL]["successful"] if FULL in judged else False
        if shown is None and wins and any(not j["successful"] for j in judged.values()):
            shown = (s, task, plans, judged)
        if not any(j["successful"] for j in judged.values()):
            all_fail.append((s, task, plans, judged) if not all_fail else (s, None, None, judged))

    def draw(title, name, s, task, plans, judged):
        """One task in a step of its own: its world, and each row's placement in the row's colour."""
        anchor = task.obs.points[task.obs.labels == task.anchor]
        placed = [r.placed for r in plans.values() if r.found]
        L.viewer.step(f"task {s}: {title}", framing(np.concatenate(placed + [anchor])))
        L.viewer.world(task.world, name, keep=False)
        if not L.viewer.goal:  # the legend names the first drawn task's query and anchor
            L.viewer.task(dict(enumerate(task.names, start=1)), task.query, task.anchor, task.goal)
        for k, (p, r) in enumerate(plans.items()):
            if r.found:
                L.viewer.points(f"{name}/{p}", r.placed, np.tile(PALETTE[1 + k % 9], (len(r.placed), 1)), 0.011)
                L.viewer.mark(f"{p}'s placement", PALETTE[1 + k % 9])
            L.say(f"{p}: {'no pose found' if not r.found else outcome(judged[p])}")

    # %% where the rows part
    # The tasks drawn are chosen by a rule, not by hand: the first task where the full model's
    # placement succeeds and some other row's does not, and the first where every row fails.
    if shown is None:
        draw(f"no task of these {n} where {FULL} succeeds and another row fails: the first", "first", *first)
        L.say("Every row did as well as the full model on every task here: try more tasks (--scenes).")
    else:
        failed = ", ".join(p for p, j in shown[3].items() if not j["successful"])
        draw(f"{FULL} succeeds, {failed} not", "parted", *shown)
    if all_fail:
        draw(f"every row fails (as on {len(all_fail)} of the {n} tasks)", "all_fail", *all_fail[0])

    # %% the table
    # Table 1's four columns, as fractions of these tasks (`eval table1` runs 100), each with its
    # standard error: two rows differ beyond their noise when their gap is larger than about
    # twice the errors combined.
    keys = ("found_predicates", "found_realistic", "successful", "stable")
    table = [[p] + [float(np.mean([r[k] for r in rows[p]])) for k in keys] for p in presets]
    se = {p: [float(np.std([r[k] for r in rows[p]]) / np.sqrt(n)) for k in keys] for p in presets}
    L.viewer.step(f"Table 1 on {n} tasks")
    L.table(f"Table 1's columns on {n} tasks", ["preset", *keys], table)
    L.table("their standard errors", ["preset", *keys], [[p] + [f"{v:.2g}" for v in se[p]] for p in presets])
    if FULL in presets:
        L.say(beyond_noise(table, se, keys))
    for p, *vals in table:
        L.figure(f"{p} successful", vals[2])
