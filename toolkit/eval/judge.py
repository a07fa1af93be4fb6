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
from ..planning.planner import rescore
from ..planning.problem import PlanResult, Problem
from ..planning.settings import DEFAULT_PRESET
from ..world import predicates as P
from ..world.seeds import judge_seeds
from ..world.tasks import Task
from ..world.transform import body_pose_after

JUDGE_DRAWS = 8  # our choice: evaluations judge realism by f's mean over 8 fresh contexts
SET_INTO = 0.01  # our choice: a pose more than 1 cm deep in another object or the kitchen is set into it
SEEN_SHORT = 0.02  # our choice: a query whose cloud ends 2 cm or more above its lowest point was seen short


@dataclass
class Settled:
    goal_holds: bool  # ground-truth goal predicates hold after settling
    moved: float  # how far the object's centre moved after placement (m)
    stable: bool  # moved < STABLE_DIST (paper: 5 cm)
    # at the pose, before physics ran (ground truth, to say why a pose moved):
    into_objects: float = 0.0  # how deep (m) it lay in the other objects (the deepest contact)
    into_kitchen: float = 0.0  # ... and in the kitchen (counter, drawer, walls)
    past_edge: bool = False  # part of it stood past the counter's edge (in x or y, at the counter's height)
    qpos: np.ndarray | None = None  # the world's positions once settled (the world itself is restored)


def outcome(judged: dict) -> str:
    """outcome_text of a judge() row."""
    return P.outcome_text(judged["successful"], judged["moved"])


def contact_depths(world, body) -> tuple:
    """How deep (m) `body` lies in the other objects and in the kitchen (body 0), from the contacts
    of the state as it is: the deepest contact of each, 0 where there is none."""
    m, d = world.model, world.data
    objects, kitchen = 0.0, 0.0
    for c in d.contact[: d.ncon]:
        b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
        if body not in (b1, b2):
            continue
        other = b2 if b1 == body else b1
        if other == 0:
            kitchen = max(kitchen, -float(c.dist))
        elif other in world.body_ids:
            objects = max(objects, -float(c.dist))
    return objects, kitchen


def past_counter_edge(v) -> bool:
    """Vertices v (n, 3) of an object standing at the counter's height reach past its edges."""
    (x0, x1), (y0, y1) = C.COUNTER_X, C.COUNTER_Y
    at_counter = v[:, 2].min() > C.COUNTER_TOP_Z - 0.03
    return bool(at_counter and (v[:, 0].min() < x0 or v[:, 0].max() > x1 or v[:, 1].min() < y0 or v[:, 1].max() > y1))


def why_moved(s: Settled, seen_short: float) -> str:
    """Why a pose that moved did, by ground truth at the pose: the camera saw the query short (its
    cloud ended `seen_short` m above its lowest point, so the plan set the seen part on the surface and
    the rest in it), or the pose was set into another object, into the kitchen, or past the counter's
    edge; "other" where none of these holds (f called a pose realistic that physics did not keep)."""
    if seen_short >= SEEN_SHORT:
        return "seen short"
    if s.into_objects > SET_INTO:
        return "into another object"
    if s.into_kitchen > SET_INTO:
        return "into the kitchen"
    return "past the counter's edge" if s.past_edge else "other"


def teleport_and_settle(world, query, terms, delta, o_j, cloud_centroid, steps=C.EVAL_SETTLE_STEPS) -> Settled:
    """Move the query to the pose delta describes (in the frame of the first term's anchor, o_j), run
    `steps` physics steps, judge with ground truth on every (goal, anchor) term.  The world is
    restored afterwards."""
    m, d = world.model, world.data
    saved = (d.qpos.copy(), d.qvel.copy(), d.time)
    b = world.body_ids[query - 1]
    pos, quat = body_pose_after(delta, d.xpos[b], d.xquat[b], cloud_centroid, o_j)
    world.set_object_pose(query, pos, quat, forward=False)
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    start = d.xipos[b].copy()
    into = contact_depths(world, b)
    edge = past_counter_edge(world.object_vertices(query))
    mujoco.mj_step(m, d, steps)
    mujoco.mj_forward(m, d)
    moved = float(np.linalg.norm(d.xipos[b] - start))
    holds = P.goal_holds(world, query, terms)
    settled = d.qpos.copy()
    d.qpos[:], d.qvel[:], d.time = saved
    mujoco.mj_forward(m, d)
    return Settled(holds, moved, moved < C.STABLE_DIST, *into, edge, settled)


def settle_plan(task: Task, result: PlanResult) -> Settled:
    """The task's query teleported to the plan's delta and settled."""
    terms = [(task.goal, task.anchor)]
    return teleport_and_settle(task.world, task.query, terms, result.delta, result.o_j, result.query_centroid)


def judged(task: Task, delta, rel_model, disc, hide: bool = True):
    """f and the goal probability of a planned delta as the evaluations judge them: means over
    JUDGE_DRAWS fresh contexts (subsamples and region draws with seeds the planner never used)."""
    delta = torch.as_tensor(delta, dtype=torch.float32)[None]
    seeds = judge_seeds(task.seed, JUDGE_DRAWS)
    _, f, gp, _ = rescore(Problem.of(task), parts.preset(DEFAULT_PRESET, rel_model, disc, hide), delta, seeds)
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
