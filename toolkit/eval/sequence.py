"""Arrangements in sequence (ours): `python -m toolkit eval sequence --tasks 50`.

Two-step and three-step tasks on the counter (world.goal_tasks.make_sequence_task), each step a
direction from one anchor, carried out by the Panda one after another, the scene sensed again
before each step (robot.arrangement).  Counted as Table 3 counts: per step, plan (a placement
found and reachable, of the steps tried), grasp (of the steps planned), placement (the step's
goal holds after settling and the object ended within 5 cm of its planned pose, of the steps
grasped); per task, planned (every step planned), and placed (every step placed and every
step's goal still holding at the end), of all tasks and of the planned tasks.  A task stops at
its first step that fails.
"""

import json

from ..planning import parts
from ..planning.settings import DEFAULT_PRESET
from ..robot.arrangement import run_sequence
from ..robot.pipeline import REPLANS
from ..sizes import FULL
from ..world import seeds
from ..world.goal_tasks import make_sequence_task
from .setup import EvalSetup, failed_lines, failure_kind, job_ik, job_models

LENGTHS = FULL.sequence_lengths


def _row(out, n_steps) -> dict:
    return {
        "steps": [
            {"planned": s.planned, "grasped": s.grasped, "placed": s.placed, "reason": s.reason} for s in out.steps
        ],
        "planned_all": len(out.steps) == n_steps and all(s.planned for s in out.steps),
        "success": out.success,
        "holds_at_end": out.holds_at_end,
    }


def _rates(rows) -> dict:
    steps = [s for r in rows for s in r["steps"]]
    planned = [s for s in steps if s["planned"]]
    grasped = [s for s in planned if s["grasped"]]
    planned_tasks = [r for r in rows if r["planned_all"]]

    def frac(a, b):
        return len(a) / len(b) if b else 0.0

    return {
        "tasks": len(rows),
        "steps_tried": len(steps),
        "step_plan": frac(planned, steps),
        "step_grasp": frac(grasped, planned),
        "step_placement": frac([s for s in grasped if s["placed"]], grasped),
        "task_planned": frac(planned_tasks, rows),
        "task_placed": frac([r for r in rows if r["success"]], rows),
        "task_placed_of_planned": frac([r for r in planned_tasks if r["success"]], planned_tasks),
    }


def sequence_task(setup: EvalSetup, item) -> dict:
    """A job: one task of n steps carried out, {log key: row}."""
    seed, n, replans = item
    rel, disc = job_models(setup)
    task = make_sequence_task(seed, n, setup.layout, setup.object_set)
    full = parts.preset(DEFAULT_PRESET, rel, disc, setup.hide)
    out = run_sequence(task.world, task.steps, full, job_ik(), seed, task.obs, replans)
    return {f"{seed}/{n}": {**_row(out, n), "task": [[q, [[list(g), a] for g, a in terms]] for q, terms in task.steps]}}


def sequence(setup: EvalSetup, tasks: int = 50, lengths: tuple = LENGTHS, replans: int = REPLANS) -> dict:
    """`tasks` tasks of each length, executed (a step planning again at most `replans` times where a
    plan gives the arm nothing to execute), a job a task (setup.run); writes sequence.json."""
    log = setup.log("sequence", replans=replans)  # a stopped run resumes
    order = [(seeds.eval_task(setup.seed, t), n) for n in lengths for t in range(tasks)]
    jobs = {f"{n}-step task seed {seed}": (seed, n, replans) for seed, n in order if f"{seed}/{n}" not in log}
    failed = setup.run(sequence_task, jobs, log, "sequence tasks", len(order))
    rows = {n: [log[f"{seed}/{m}"] for seed, m in order if m == n and f"{seed}/{m}" in log] for n in lengths}
    out = {
        "tasks_per_length": tasks,
        "failed_jobs": failed,
        "replans": replans,
        "by_length": {str(n): _rates(rows[n]) for n in lengths},
    }
    reasons = [failure_kind(s["reason"]) for n in lengths for r in rows[n] for s in r["steps"] if not s["placed"]]
    out["failures"] = {k: reasons.count(k) for k in sorted(set(reasons))}
    with open(setup.path("sequence.json"), "w") as fh:
        json.dump({**out, "rows": {str(n): rows[n] for n in lengths}}, fh, indent=1)
    return out


def format_sequence(out: dict) -> str:
    lines = [
        f"Arrangements in sequence, {out['tasks_per_length']} tasks a length (% ; Table 3's counting per step;"
        f" a step plans again at most {out['replans']} times where a plan gives the arm nothing to execute)",
        f"{'steps':>6s} {'step plan':>10s} {'grasp':>7s} {'placement':>10s} {'task planned':>13s}"
        f" {'task placed':>12s} {'placed of planned':>18s}",
    ]
    for n, r in out["by_length"].items():
        cells = [r["step_plan"], r["step_grasp"], r["step_placement"], r["task_planned"], r["task_placed"]]
        widths = (10, 7, 10, 13, 12)
        text = "".join(f" {100 * v:>{w}.1f}" for v, w in zip(cells, widths))
        lines.append(f"{n:>6s}{text} {100 * r['task_placed_of_planned']:>18.1f}")
    if out["failures"]:
        lines.append("failed steps: " + "; ".join(f"{k} ({v})" for k, v in out["failures"].items()))
    return "\n".join(lines + failed_lines(out))
