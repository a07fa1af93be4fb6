"""Table 3 in simulation: each held-out object picked and placed by the Panda, on the counter and
on the counter with the large box, each seen and standing free (world.tasks.make_task).  A trial
is planned (the planner found a placement the arm can execute, planning again at most `replans`
times where a plan gives the arm nothing to execute: robot.pipeline), grasped (the object rose
with the hand) and placed (the goal holds after settling and the object ended within 5 cm of its
planned pose); placement is counted on the grasped trials.
"""

import json

import numpy as np

from ..planning import parts
from ..planning.settings import DEFAULT_PRESET
from ..robot import run_task
from ..robot.pipeline import REPLANS
from ..world import ycb
from ..world.object_sets import task_objects
from ..world.objects import HELD_OUT
from ..world.seeds import table3_trial
from ..world.tasks import make_task
from .setup import EvalSetup, failed_lines, failure_kind, job_ik, job_models

PAPER_T3 = {
    "table": {"plan": 0.95, "grasp": 0.75, "placement": 1.00},
    "table_with_box": {"plan": 0.75, "grasp": 0.56, "placement": 0.60},
}


def _metres(x):
    """A distance for the JSON: rounded to 0.1 mm; None where there is none (inf: no other object, no
    directional goal; nan: not placed)."""
    return round(float(x), 4) if np.isfinite(x) else None


def _rates(rows):
    grasped = [r for r in rows if r[2]]
    return {
        "plan": float(np.mean([r[1] for r in rows])),
        "grasp": float(np.mean([r[2] for r in rows])),
        "placement": float(np.mean([r[3] for r in grasped])) if grasped else float("nan"),
        "trials": len(rows),
        "grasped": len(grasped),
        "placed": int(sum(r[3] for r in rows)),
        "replanned": int(sum(r[7]["plans"] > 1 for r in rows)),  # trials that planned again ...
        "planned_on_replan": int(sum(r[7]["plans"] > 1 and r[1] for r in rows)),  # ... and were then planned
    }


def _trial(seed, box, name, set_seed, preset, ik, setup, replans):
    """One Table 3 trial: (object, planned, grasped, placed, reason, set, seed, placement detail)."""
    try:
        task = _task(seed, box, name, setup)
    except RuntimeError as e:
        return (name, False, False, False, str(e), set_seed, seed, {"plans": 0})  # no task, no plan
    o = run_task(task, preset, ik, seed=seed, replans=replans)
    ex = o.execution
    detail = {"plans": o.plans} | (
        {}
        if ex is None or ex.rank < 0
        else {  # the placement executed, for tracing failures
            "rank": ex.rank,
            "grasp": ex.grasp.kind,
            "grasp_order": ex.grasp.order,  # its place among the grasps found (8 or more: past the best 8)
            "turn_deg": round(float(np.degrees(ex.turn)), 1),
            "clearance_m": _metres(ex.clearance),
            "slack_m": _metres(ex.slack),
            "moved_m": _metres(ex.moved),
            "grip_n": round(float(ex.grip), 1),
        }
    )
    return (name, bool(o.planned), bool(o.grasped), bool(o.placed), o.reason, set_seed, seed, detail)


def _task(seed, box, name, setup):
    """The trial's task: the named query seen and standing free; a user's object (setup.queries) in
    the place of a shipped query (the k-th user's object in the k-th's, in turn), in the first of
    the task's layouts it is seen in, so that its trials' scenes are the shipped queries' kind."""
    kw = dict(big_box=box, reachable=True, layout=setup.layout, object_set=setup.object_set)
    own = [q.name for q in setup.queries]
    if name not in own:
        return make_task(seed, query_name=name, **kw)
    from ..world.user_object import task_with

    shipped = queries(setup.object_set)
    stand_in = shipped[own.index(name) % len(shipped)]
    return task_with(setup.queries[own.index(name)], lambda r: make_task(seed, query_name=stand_in, redraw=r, **kw))


def queries(object_set: str) -> tuple:
    """Table 3's query objects: the eight held-out shapes, or the YCB scans the Panda's hand can take."""
    if object_set == "procedural":
        return HELD_OUT
    return tuple(n for n in task_objects(object_set) if ycb.fits_hand(n))


def table3(
    setup: EvalSetup, sets: int = 1, trials: int = 3, objects: tuple | None = None, replans: int = REPLANS
) -> dict:
    """Table 3 in simulation: each held-out object as the query, `trials` trials, two settings (the
    counter, the counter with the large box); `sets` trial sets (seeds seed .. seed + sets - 1),
    each reported and all pooled; replans: how often a trial may plan again (0: one plan, as the
    paper's planner); objects: the queries (default: the object set's held-out shapes, or its YCB
    scans the hand can take).  Writes table3.json."""
    objects = tuple(objects or queries(setup.object_set))
    seeds = list(range(setup.seed, setup.seed + sets))
    out = {"settings": {}, "per_object": {}, "failures": {}, "seeds": seeds, "per_seed": {}, "runs": {}}
    out["replans"] = replans
    log = setup.log("table3", replans=replans)  # a stopped run resumes
    order = {  # every trial: (setting, box, object, set seed) by its task seed
        table3_trial(set_seed, objects.index(name), t, box): (setting, box, name, set_seed)
        for setting, box in (("table", False), ("table_with_box", True))
        for set_seed in seeds
        for name in objects
        for t in range(trials)
    }
    jobs = {f"table3 trial seed {seed} ({v[0]}, {v[2]})": (seed, *v[1:], replans) for seed, v in order.items()}
    jobs = {k: v for k, v in jobs.items() if v[0] not in log}
    out["failed_jobs"] = setup.run(table3_trial_job, jobs, log, "table3 trials", len(order))
    for setting in ("table", "table_with_box"):
        rows = [tuple(log[seed]) for seed, v in order.items() if v[0] == setting and seed in log]
        _summarise(out, setting, rows, seeds, objects)
    out["paper"] = PAPER_T3
    with open(setup.path("table3.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    return out


def table3_trial_job(setup: EvalSetup, item) -> dict:
    """A job: one trial, {its task seed: its row}."""
    seed, box, name, set_seed, replans = item
    rel, disc = job_models(setup)
    preset = parts.preset(DEFAULT_PRESET, rel, disc, setup.hide)
    return {seed: _trial(seed, box, name, set_seed, preset, job_ik(), setup, replans)}


def _summarise(out, setting, rows, seeds, objects):
    out["settings"][setting] = _rates(rows)
    for set_seed in seeds:
        out["per_seed"].setdefault(str(set_seed), {})[setting] = _rates([r for r in rows if r[5] == set_seed])
    out["per_object"][setting] = {n: [list(r[1:4]) for r in rows if r[0] == n] for n in objects}
    out["runs"][setting] = [
        dict(zip(("object", "planned", "grasped", "placed", "reason", "set", "seed", "placement"), r)) for r in rows
    ]  # every trial, with the task seed to rerun it
    reasons = {}
    for r in rows:
        if not r[3]:
            reasons[failure_kind(r[4])] = reasons.get(failure_kind(r[4]), 0) + 1
    out["failures"][setting] = reasons


def format_table3(out: dict) -> str:
    lines = ["Table 3 in simulation (ours [paper]); placement is conditioned on a successful grasp"]
    lines.append(f"  a trial plans again at most {out['replans']} times where a plan gives the arm nothing to execute")
    if len(out["seeds"]) > 1:
        for set_seed, per in out["per_seed"].items():
            lines.append(
                f"  seed {set_seed}: "
                + ";  ".join(
                    f"{k} {100 * v['plan']:.1f} / {100 * v['grasp']:.1f} / {100 * v['placement']:.1f}"
                    for k, v in per.items()
                )
            )
        lines.append(f"  pooled over seeds {out['seeds'][0]}-{out['seeds'][-1]}:")
    lines += _per_object_lines(out)
    for setting, v in out["settings"].items():
        ref = PAPER_T3[setting]
        lines.append(
            f"  {setting:15s} plan {100 * v['plan']:5.1f}% [{100 * ref['plan']:.0f}]  grasp {100 * v['grasp']:5.1f}% "
            f"[{100 * ref['grasp']:.0f}]  placement {100 * v['placement']:5.1f}% [{100 * ref['placement']:.0f}]"
            f"  ({v['trials']} trials)"
        )
        lines.append(
            f"    trials planned again: {v['replanned']}, of them then planned: {v['planned_on_replan']};"
            f"  failures: {out['failures'][setting]}"
        )
    return "\n".join(
        lines + failed_lines(out) + [f"  left out: {f}: {why}" for f, why in out.get("left_out", {}).items()]
    )


def _per_object_lines(out: dict) -> list:
    """Each object's planned / grasped / placed trials, on the counter and with the large box."""
    lines = ["  per object, planned / grasped / placed of its trials (counter; large box):"]
    for name in out["per_object"].get("table", {}):
        cells = []
        for setting in ("table", "table_with_box"):
            rows = out["per_object"].get(setting, {}).get(name, [])
            cells.append(" / ".join(str(sum(r[k] for r in rows)) for k in range(3)) + f" of {len(rows)}")
        lines.append(f"    {name:26s} {cells[0]};  {cells[1]}")
    return lines
