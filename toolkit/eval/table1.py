"""Table 1 in simulation: the planner's presets on held-out tasks.

Tasks (world.tasks): random kitchens with held-out objects on the counter or in the open top
drawer, a random query/anchor pair and a random goal from in_front_of, behind, left_of, right_of.
A plan is executed by moving the query to the planned pose in MuJoCo and running 500 physics
steps (judge.py); the ground-truth rules then judge the goal ("successful": the paper's full model
is successful in 84 scenes but stable in 71, so it does not ask for stability), and the centre's
motion stability.  Ours: "successful_and_stable" asks for both; "successful_and_realistic" asks
for "found realistic" too, which is how the paper seems to count (in each of its ablation rows,
successful equals found realistic).  Ours too: which tasks have a pose that meets the goal by
ground truth (world.goal_tasks.pose_exists), each preset's four columns on those, and the tasks,
those with a pose and the successful ones by where the anchor stands (in the open drawer or on
the counter).  With support (ours), the planner also asks for pick and place's support check
(planning.seen_scene).
"""

import json

import numpy as np

from ..planning import PRESETS, Problem, find_placement, parts
from ..world import kitchen, seeds
from ..world.goal_tasks import EXIST_GRID, EXIST_YAWS, pose_exists
from .judge import judge
from .setup import EvalSetup, failed_lines, job_models

PAPER_T1 = {
    "full_lf100": (93, 87, 84, 71),
    "full_lf1": (94, 81, 78, 67),
    "no_discriminator": (100, 3, 3, 25),
    "mean_only": (96, 27, 27, 39),
    "mdn_prior": (99, 6, 6, 42),
}
KEYS = ("found_predicates", "found_realistic", "successful", "stable")  # the paper's four columns
EXTRA = ("successful_and_stable", "successful_and_realistic")  # ours


def table1(setup: EvalSetup, scenes: int = 100, presets: tuple = PRESETS) -> dict:
    """Plan every preset on `scenes` tasks and judge each plan; writes table1.json and table1.png.
    A task is one job (setup.run); the table is made from the run log, in the tasks' order."""
    log = setup.log("table1")  # a stopped run resumes
    order = [seeds.eval_task(setup.seed, s) for s in range(scenes)]
    jobs = {}
    for s, seed in enumerate(order):
        missing = [k for k in [f"{seed}/exists"] + [f"{seed}/{p}" for p in presets] if k not in log]
        if missing:
            jobs[f"table1 task {s} (seed {seed})"] = (s, seed, missing)
    failed = setup.run(table1_task, jobs, log, "table1 scenes", scenes)
    rows, times = {p: [] for p in presets}, {p: [] for p in presets}
    exists, in_drawer = [], []
    for seed in order:
        if not all(f"{seed}/{k}" in log for k in ("exists",) + tuple(presets)):
            continue  # a task whose job failed (failed_jobs): left out of the table
        exists.append(log[f"{seed}/exists"]["exists"])
        in_drawer.append(log[f"{seed}/exists"].get("anchor_in_drawer"))  # None where the log's row lacks it
        for p in presets:
            row = dict(log[f"{seed}/{p}"])
            times[p].append(row.pop("seconds"))
            rows[p].append(row)
    out = _table(len(exists), setup.support, presets, rows, times, exists, in_drawer)
    out["failed_jobs"] = failed
    out["plot"] = plot_table1(out, setup.path("table1.png"))
    with open(setup.path("table1.json"), "w") as fh:
        json.dump({**out, "rows": rows}, fh, indent=1)
    return out


def table1_task(setup: EvalSetup, item) -> dict:
    """A job: one task's rows still missing from the log (whether a pose exists, each preset's
    judged plan), {log key: row}."""
    s, seed, missing = item
    rel, disc = job_models(setup)
    try:
        task = setup.task(seed, s)
    except RuntimeError as e:  # a user's object that does not stand or is not seen where the query stood
        return {key: _no_task(key, str(e)) for key in missing}
    out, problem = {}, None
    for key in missing:
        if key.endswith("/exists"):
            goal = [(task.goal, task.anchor)]
            out[key] = {"exists": pose_exists(task.world, task.query, goal), "anchor_in_drawer": anchor_in_drawer(task)}
            continue
        problem = problem or Problem.of(task, check_support=setup.support)
        res = find_placement(problem, parts.preset(key.split("/")[1], rel, disc, setup.hide), seed=s)
        out[key] = {**judge(task, res, rel, disc, setup.hide), "seconds": res.seconds}
    return out


def _no_task(key: str, why: str) -> dict:
    """The rows of a task that could not be made with a user's object: no pose, nothing found."""
    if key.endswith("/exists"):
        return {"exists": False, "anchor_in_drawer": False, "why": why}
    return {**dict.fromkeys(KEYS + EXTRA, False), "moved": None, "realism": None, "seconds": 0.0, "why": why}


def _table(scenes, support, presets, rows, times, exists, in_drawer) -> dict:
    return {
        "scenes": scenes,
        "support": support,
        "variants": {p: _means(rows[p]) for p in presets},
        "plan_seconds_median": {p: float(np.median(times[p])) for p in presets},
        "with_pose": {
            "tasks": int(sum(exists)),
            "exists": exists,  # per task, in the rows' order
            "variants": {p: _means([r for r, e in zip(rows[p], exists) if e]) for p in presets},
        },
        "by_anchor": _by_anchor(rows, exists, in_drawer),
        "paper": {p: dict(zip(KEYS, [v / 100 for v in PAPER_T1[p]])) for p in presets if p in PAPER_T1},
    }


def anchor_in_drawer(task) -> bool:
    """Whether the task's anchor stands in the open drawer (its base below the drawer's rim)."""
    return bool(task.world.object_vertices(task.anchor)[:, 2].min() < kitchen.drawer_box(True)[2][1])


def _by_anchor(rows: dict, exists: list, in_drawer: list) -> dict | None:
    """Tasks, tasks with a pose and each preset's successful count, by where the anchor stands (the
    open drawer or the counter); None where the log does not say."""
    if any(d is None for d in in_drawer):
        return None
    out = {}
    for place, want in (("drawer", True), ("counter", False)):
        idx = [k for k, d in enumerate(in_drawer) if d == want]
        out[place] = {
            "tasks": len(idx),
            "with_pose": int(sum(exists[k] for k in idx)),
            "successful": {p: int(sum(r[k]["successful"] for k in idx)) for p, r in rows.items()},
        }
    return out


def _means(rows: list) -> dict:
    """Each column's share of the rows (NaN where there are none)."""
    return {k: float(np.mean([r[k] for r in rows])) if rows else float("nan") for k in KEYS + EXTRA}


def format_table1(out: dict) -> str:
    names = list(out["variants"])
    n = max(18, *(len(p) + 1 for p in names))  # the name column fits the longest name
    lines = [
        f"Table 1 on {out['scenes']} scenes (ours [paper], % of scenes)",
        f"{'variant':{n}s}" + "".join(f"{k:>26s}" for k in KEYS + EXTRA),
    ]
    for p in names:
        ref = [f"{v:>3d}" for v in PAPER_T1[p]] if p in PAPER_T1 else ["  -"] * 4
        lines.append(
            f"{p:{n}s}"
            + "".join(f"{100 * out['variants'][p][k]:>19.0f} [{ref[i]}]" for i, k in enumerate(KEYS))
            + "".join(f"{100 * out['variants'][p][k]:>26.0f}" for k in EXTRA)
        )
    wp = out["with_pose"]
    lines.append(
        f"on the {wp['tasks']} of {out['scenes']} tasks with a pose that meets the goal by ground truth (ours: the"
        f" counter or the open drawer's seen floor, {EXIST_YAWS} turns of the query, a {100 * EXIST_GRID:.0f} cm grid),"
        " % of those:"
    )
    for p in names:
        lines.append(f"{p:{n}s}" + "".join(f"{100 * wp['variants'][p][k]:>26.0f}" for k in KEYS + EXTRA))
    if out.get("by_anchor"):
        for place, b in out["by_anchor"].items():
            where = "in the open drawer" if place == "drawer" else "on the counter"
            done = ", ".join(f"{p} {n}" for p, n in b["successful"].items())
            lines.append(f"anchor {where}: {b['tasks']} tasks, {b['with_pose']} with a pose; successful: {done}")
    if any(p not in PAPER_T1 for p in names):
        lines.append("(rows without paper figures are ours, e.g. uniform: a uniform sampler in place of the prior)")
    lines += failed_lines(out)
    lines.append(f"bar chart: {out['plot']}")
    return "\n".join(lines)


def plot_table1(out: dict, png: str) -> str:
    """Table 1 as grouped bars: a group per column, a bar per preset (ours solid, the paper's as a
    black tick on it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(out["variants"])
    fig, ax = plt.subplots(figsize=(8, 3.6))
    w = 0.8 / len(names)
    for i, p in enumerate(names):
        xs = np.arange(len(KEYS)) + (i - (len(names) - 1) / 2) * w
        ax.bar(xs, [100 * out["variants"][p][k] for k in KEYS], w, label=p, color=f"C{i}")
        if p in PAPER_T1:
            ax.scatter(xs, PAPER_T1[p], marker="_", s=180, c="k", zorder=3, label="paper" if i == 0 else None)
    ax.set_xticks(np.arange(len(KEYS)), [k.replace("_", " ") for k in KEYS])
    ax.set_ylabel(f"% of {out['scenes']} scenes"), ax.set_ylim(0, 105), ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=len(names) + 1, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png
