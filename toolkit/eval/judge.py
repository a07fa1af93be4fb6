"""The physics judge: a planned delta is carried out by moving the query there in MuJoCo, and
after 500 physics steps the ground-truth rules judge the goal and the centre's motion its
stability (Table 1, Figure 4).  Realism is judged by f's mean over JUDGE_DRAWS fresh contexts.
"""

from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from .. import config as C
from ..planning import parts
from ..planning.planner import PlanResult, Problem, rescore
from ..world import predicates as P
from ..world.tasks import Task
from ..world.transform import body_pose_after

JUDGE_DRAWS = 8  # our choice: evaluations judge realism by f's mean over 8 fresh contexts


@dataclass
class Settled:
    goal_holds: bool  # ground-truth goal predicates hold after settling
    moved: float  # how far the object's centre moved after placement (m)
    stable: bool  # moved < STABLE_DIST (paper: 5 cm)


def teleport_and_settle(
    world, query, anchor, goal, delta, o_j, cloud_centroid, steps=C.EVAL_SETTLE_STEPS, more=()
) -> Settled:
    """Move the query to the pose delta describes, run `steps` physics steps, judge with ground truth
    (every (goal, anchor) term: this one and those of `more`).  The world is restored afterwards."""
    m, d = world.model, world.data
    saved = (d.qpos.copy(), d.qvel.copy(), d.time)
    b = world.body_ids[query - 1]
    pos, quat = body_pose_after(delta, d.xpos[b], d.xquat[b], cloud_centroid, o_j)
    a = world.object_qpos_adr(query)
    d.qpos[a : a + 3], d.qpos[a + 3 : a + 7] = pos, quat
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    start = d.xipos[b].copy()
    mujoco.mj_step(m, d, steps)
    mujoco.mj_forward(m, d)
    moved = float(np.linalg.norm(d.xipos[b] - start))
    terms = [(goal, anchor)] + list(more)
    truth = P.ground_truth(world, [(query, a) for _, a in terms])
    holds = bool(all(row[P.INDEX[g]] for row, (gs, _) in zip(truth, terms) for g in gs))
    d.qpos[:], d.qvel[:], d.time = saved
    mujoco.mj_forward(m, d)
    return Settled(holds, moved, moved < C.STABLE_DIST)


def settle_plan(task: Task, result: PlanResult) -> Settled:
    """The task's query teleported to the plan's delta and settled."""
    return teleport_and_settle(
        task.world, task.query, task.anchor, task.goal, result.delta, result.o_j, result.query_centroid
    )


def judged(task: Task, delta, rel_model, disc, hide: bool = True):
    """f and the goal probability of a planned delta as the evaluations judge them: means over
    JUDGE_DRAWS fresh contexts (subsamples and region draws with seeds the planner never used)."""
    delta = torch.as_tensor(delta, dtype=torch.float32)[None]
    seeds = [task.seed * 31 + 100_003 + k for k in range(JUDGE_DRAWS)]  # not the planner's seeds
    _, f, gp, _ = rescore(Problem.of(task), parts.preset("full_lf100", rel_model, disc, hide), delta, seeds)
    return f, gp


def judge(task: Task, result: PlanResult, rel_model, disc, hide: bool = True) -> dict:
    """The four columns of Table 1 for one plan, and ours: successful and stable, successful and
    realistic, how far it moved, its judged realism."""
    if not result.found:
        return {
            "found_predicates": False,
            "found_realistic": False,
            "successful": False,
            "stable": False,
            "successful_and_stable": False,
            "successful_and_realistic": False,
            "moved": None,
            "realism": None,
        }
    f, gp = judged(task, result.delta, rel_model, disc, hide)
    out = settle_plan(task, result)
    realistic = bool(f[0] > C.EPS_F)
    return {
        "found_predicates": bool(gp[0] > C.EPS_RHO),
        "found_realistic": realistic,
        "successful": out.goal_holds,
        "stable": out.stable,
        "successful_and_stable": out.goal_holds and out.stable,
        "successful_and_realistic": out.goal_holds and realistic,
        "moved": out.moved,
        "realism": float(f[0]),
    }
