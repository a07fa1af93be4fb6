"""Goals over several anchors (ours): `python -m toolkit eval goals --scenes 100`.

Each scene (world.goal_tasks.make_goal_task) asks the query to meet two terms over two anchors,
e.g. right_of the box and near the can.  Two planners, both full_lf100:

    two_terms         the planner given both terms (Eq. 1 and Eq. 4 over every term, the prior a
                      mixture of the per-anchor priors: planning.planner)
    first_term_only   the reference: today's planner given the first term alone

Both are judged on both terms, with Table 1's columns: found predicates (the judged goal
probability passes eps_rho on every term), found realistic (the judged f passes eps_f),
successful (every term holds after 500 physics steps), stable.  The rates are over the scenes
where a pose exists (world.goal_tasks.pose_exists), and over all scenes beside.
"""

import json

import numpy as np
import torch

from .. import config as C
from ..planning import Problem, find_placement, parts
from ..planning.planner import rescore
from ..planning.settings import DEFAULT_PRESET
from ..world import seeds
from ..world.goal_tasks import GoalTask, make_goal_task
from .judge import JUDGE_DRAWS, teleport_and_settle
from .setup import EvalSetup, failed_lines, job_models

KEYS = ("found_predicates", "found_realistic", "successful", "stable")
PLANNERS = ("two_terms", "first_term_only")


def goal_problem(task: GoalTask, terms=None) -> Problem:
    """The planning problem of `terms` (default all of the task's) from what the camera saw."""
    return Problem(task.obs.points, task.obs.labels, task.query, terms or task.terms, task.obs.camera)


def judge_goal(task: GoalTask, result, rel, disc, hide: bool = True) -> dict:
    """Table 1's columns for one plan, on every term of the task."""
    if not result.found:
        return {k: False for k in KEYS} | {"moved": None}
    draws = seeds.judge_seeds(task.seed, JUDGE_DRAWS)
    delta = torch.as_tensor(result.delta, dtype=torch.float32)[None]
    _, f, gp, _ = rescore(goal_problem(task), parts.preset(DEFAULT_PRESET, rel, disc, hide), delta, draws)
    out = teleport_and_settle(task.world, task.query, task.terms, result.delta, result.o_j, result.query_centroid)
    return {
        "found_predicates": bool(gp[0] > C.EPS_RHO),
        "found_realistic": bool(f[0] > C.EPS_F),
        "successful": out.goal_holds,
        "stable": out.stable,
        "moved": out.moved,
    }


def goals_task(setup: EvalSetup, item) -> dict:
    """A job: one scene's rows still missing from the log, {log key: row}: each planner's judged plan."""
    s, seed, missing = item
    rel, disc = job_models(setup)
    task = make_goal_task(seed, setup.layout, setup.object_set)
    out = {}
    for key in missing:
        terms = task.terms if key.endswith("/two_terms") else task.terms[:1]
        res = find_placement(goal_problem(task, terms), parts.preset(DEFAULT_PRESET, rel, disc, setup.hide), s)
        row = judge_goal(task, res, rel, disc, setup.hide)
        terms_text = [[list(g), a] for g, a in task.terms]
        out[key] = {**row, "exists": task.exists, "terms": terms_text, "seconds": res.seconds}
    return out


def goals(setup: EvalSetup, scenes: int = 100) -> dict:
    """Both planners on `scenes` two-term tasks, a job a scene (setup.run); writes goals.json."""
    log = setup.log("goals")  # a stopped run resumes
    order = [seeds.eval_task(setup.seed, s) for s in range(scenes)]
    jobs = {}
    for s, seed in enumerate(order):
        missing = [f"{seed}/{p}" for p in PLANNERS if f"{seed}/{p}" not in log]
        if missing:
            jobs[f"goals task {s} (seed {seed})"] = (s, seed, missing)
    failed = setup.run(goals_task, jobs, log, "goals scenes", scenes)
    rows = {p: [] for p in PLANNERS}
    exists, times = [], {p: [] for p in PLANNERS}
    for seed in order:
        if not all(f"{seed}/{p}" in log for p in PLANNERS):
            continue  # a scene whose job failed (failed_jobs): left out
        for p in PLANNERS:
            row = dict(log[f"{seed}/{p}"])
            times[p].append(row.pop("seconds"))
            rows[p].append(row)
        exists.append(rows[PLANNERS[0]][-1]["exists"])
    where = np.array(exists, bool)

    def rates(p, mask):
        return {k: float(np.mean([r[k] for r, m in zip(rows[p], mask) if m])) if mask.any() else 0.0 for k in KEYS}

    out = {
        "scenes": len(exists),
        "failed_jobs": failed,
        "scenes_with_a_pose": int(where.sum()),
        "where_a_pose_exists": {p: rates(p, where) for p in PLANNERS},
        "all_scenes": {p: rates(p, np.ones(len(where), bool)) for p in PLANNERS},
        "plan_seconds_median": {p: float(np.median(times[p])) for p in PLANNERS},
    }
    ref = out["where_a_pose_exists"]["first_term_only"]["successful"]
    out["successful_ratio"] = out["where_a_pose_exists"]["two_terms"]["successful"] / ref if ref else None
    with open(setup.path("goals.json"), "w") as fh:
        json.dump({**out, "rows": rows}, fh, indent=1)
    return out


def format_goals(out: dict) -> str:
    lines = [
        f"Goals over two anchors: {out['scenes']} scenes, {out['scenes_with_a_pose']} where a pose meets both terms"
        " (% of those; all scenes in brackets)",
        f"{'planner':18s}" + "".join(f"{k:>22s}" for k in KEYS) + f"{'plan time':>12s}",
    ]
    for p in PLANNERS:
        a, b = out["where_a_pose_exists"][p], out["all_scenes"][p]
        cells = "".join(f"{100 * a[k]:>15.0f} [{100 * b[k]:3.0f}]" for k in KEYS)
        lines.append(f"{p:18s}{cells}{out['plan_seconds_median'][p]:>11.2f}s")
    if out["successful_ratio"] is not None:
        lines.append(f"successful, two terms / first term only: {out['successful_ratio']:.2f}x")
    lines += failed_lines(out)
    return "\n".join(lines)
