"""Lesson 09: ablations, Table 1's rows side by side.

The planner is made of swappable parts, and Table 1 of the paper swaps them: the full model
(lambda_f = 100 and 1), no discriminator (lambda_f = 0, no Eq. 3), the prior's component means
only, and the MDN density as the realism score.  In the paper, without the discriminator the
planner finds poses the relation predictor likes that are not physically realistic (3 of 100
successful).  Here p_rho has learned that a directional relation asks for the same surface, so
most of those poses still stand; the rows part on f's judgement ("found realistic").

Planning 100 tasks with five presets takes many minutes on a laptop, so the lesson reads Table 1
from a recorded run shipped with the checkpoints (`checkpoints/table1_run`, made by `python -m
toolkit eval table1 --scenes 100 --workers 2 --out checkpoints/table1_run`), draws it with each
row's interval, and plans live only the tasks where the rows part, chosen from the record by a
rule: the first where the full model succeeds and stands and an ablation does not succeed, and
the first where every row fails.  `--scenes N` plans the table afresh on N tasks instead.  The tasks are the
record's (Table 1's procedural objects), whatever --objects says.
"""

# %% setup: the recorded run, and the presets, each a planner made of parts
# `parts.preset(name, rel, disc)` (planning/planner parts) returns the sampler, the realism scorer,
# the predicate scorer and the planner's settings of one row.  The recorded run's rows are
# `eval table1`'s run log: one line per task and preset, judged by the shipped discriminator and
# by physics (500 steps, eval/judge.py).
import os

import numpy as np

from toolkit import config as C
from toolkit.eval.judge import judge, outcome
from toolkit.eval.record import KEYS, interval, load_record, parted_tasks, plot_rows, table_of
from toolkit.eval.setup import EvalSetup
from toolkit.fanout import JOB_THREADS
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import DEFAULT_PRESET, PRESETS, Problem, find_placement, parts
from toolkit.viewer import PALETTE, framing
from toolkit.world import seeds

FULL = DEFAULT_PRESET  # the row the others are compared with: the paper's full model
RECORD = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "checkpoints", "table1_run")


def extra(ap):
    ap.add_argument("--presets", default=",".join(PRESETS), help="comma-separated rows")
    ap.add_argument("--scenes", type=int, default=None, help="plan the table afresh on this many tasks (slow)")


TRY_THIS = (
    "--scenes 6 --presets full_lf100,no_discriminator",
    "The table planned afresh on six tasks: its intervals are wide, and the two rows may not part at "
    "all on so few; the recorded 100 tasks tell them apart.",
)

with Lesson("09_ablations", __doc__, extra=extra, try_this=TRY_THIS) as L:
    import torch

    torch.set_num_threads(JOB_THREADS)  # as `eval table1` plans, so that a live plan is the recorded one
    rel, disc = load_models()
    presets = {p: parts.preset(p, rel, disc) for p in L.args.presets.split(",")}
    recorded = load_record(RECORD, list(presets))
    settings = recorded["settings"]  # the record's tasks: its seed, layout and objects (procedural: Table 1's)
    setup = EvalSetup(
        os.path.join(L.args.out, "table1"),
        seed=settings["seed"],
        hide=settings["hide"],
        support=settings["support"],
        layout=settings["layout"],
        object_set=settings.get("objects", C.OBJECT_SET),
    )
    if L.args.scenes:
        # %% the table planned afresh
        # Every preset plans the same tasks with the same seeds (`eval table1`'s), and physics judges each.
        from toolkit.eval.table1 import table1_task

        n = min(L.args.scenes, L.sizes.ablation_scenes or L.args.scenes)
        rows = {p: [] for p in presets}
        for s in range(n):
            seed = seeds.eval_task(setup.seed, s)
            got = table1_task(setup, (s, seed, [f"{seed}/{p}" for p in presets]))
            for p in presets:
                rows[p].append(got[f"{seed}/{p}"])
        record = {"tasks": list(range(n)), "rows": rows, "source": f"planned here on {n} tasks"}
    else:
        record = recorded

    # %% Table 1, with each row's interval
    # Each column is a share of the tasks; its interval (95%, Wilson's) says how far the share
    # could be from the planner's true rate on tasks like these.  Two rows part where their
    # intervals do not overlap.
    table = table_of(record["rows"], list(presets))
    n = len(record["tasks"])
    L.viewer.step(f"Table 1 on {n} tasks ({record['source']})")
    L.image("Table 1's columns with their 95% intervals", plot_rows(table, n, L.path("table1.png")))
    L.table(
        f"Table 1's columns on {n} tasks", ["preset", *KEYS], [[p] + [t[k] for k in KEYS] for p, t in table.items()]
    )
    for p, t in table.items():
        lo, hi = interval(t["successful"], n)
        L.say(f"{p}: successful {100 * t['successful']:.0f}% (95% interval {100 * lo:.0f}-{100 * hi:.0f}%)")
        L.figure(f"{p} successful", t["successful"])

    # %% where the rows part, planned live
    # The tasks are chosen from the record by a rule, not by hand: the first where the full model
    # succeeds and stands (moved under 5 cm) and another row does not succeed, and the first where
    # every row fails.  Each preset's plan
    # of a task is a step, its placement in the preset's colour; the line under it is the outcome,
    # beside the recorded one.
    def live(title, s, seed):
        task = setup.task(seed)
        anchor = task.obs.points[task.obs.labels == task.anchor]
        query = task.obs.points[task.obs.labels == task.query]
        goal = f"put the {task.names[task.query - 1]} {' and '.join(task.goal)} the {task.names[task.anchor - 1]}"
        goal = goal.replace("_", " ")
        same = 0
        for k, (p, preset) in enumerate(presets.items()):
            res = find_placement(Problem.of(task, check_support=setup.support), preset, seed=s)
            row = judge(task, res, rel, disc, setup.hide)
            seen = [anchor, query] + ([res.placed] if res.found else [])
            L.viewer.step(f"task {s}, {title}: {goal}; {p}", framing(np.concatenate(seen)))
            L.viewer.world(task.world, f"task{s}/{p}", keep=False)
            if res.found:
                colour = np.tile(PALETTE[1 + k % 9], (len(res.placed), 1))
                L.viewer.points(f"task{s}/{p}/placement", res.placed, colour, 0.011)
            recorded = record["rows"][p][record["tasks"].index(s)] if s in record["tasks"] else None
            same += recorded is not None and all(row[c] == recorded[c] for c in KEYS)
            said = "no pose found" if not res.found else outcome(row)
            L.say(f"{p} on task {s}: {said}" + ("" if recorded is None else f" (recorded: {outcome(recorded)})"))
        return same

    chosen = parted_tasks(record, FULL)
    reproduced = 0
    for title, s in chosen:
        reproduced += live(title, s, seeds.eval_task(setup.seed, s))
    if not chosen:
        L.say("No task of the record parts the rows, and none fails every row: nothing to plan live.")
    L.figure("live rows that match the record", f"{reproduced} of {len(chosen) * len(presets)}")
