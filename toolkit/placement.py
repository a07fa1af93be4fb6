"""Placing the query object at a planned delta in MuJoCo and measuring the outcome by physics."""
from dataclasses import dataclass

import mujoco
import numpy as np

from . import config as C
from . import predicates as P
from .transform import body_pose_after


@dataclass
class Outcome:
    goal_holds: bool      # ground-truth goal predicates hold after settling
    moved: float          # how far the object's centre moved after placement (m)
    stable: bool          # moved < STABLE_DIST (paper: 5 cm)

    @property
    def success(self):
        return self.goal_holds


def teleport_and_settle(world, query, anchor, goal, delta, o_j, cloud_centroid, steps=C.EVAL_SETTLE_STEPS):
    """Move the query to the pose delta describes, run `steps` physics steps, judge with ground truth.
    The world is restored afterwards."""
    m, d = world.model, world.data
    saved = (d.qpos.copy(), d.qvel.copy(), d.time)
    b = world.body_ids[query - 1]
    pos, quat = body_pose_after(delta, d.xpos[b], d.xquat[b], cloud_centroid, o_j)
    a = world.object_qpos_adr(query)
    d.qpos[a:a + 3], d.qpos[a + 3:a + 7] = pos, quat
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    start = d.xipos[b].copy()
    mujoco.mj_step(m, d, steps)
    mujoco.mj_forward(m, d)
    moved = float(np.linalg.norm(d.xipos[b] - start))
    truth = P.ground_truth(world, [(query, anchor)])[0]
    holds = bool(all(truth[P.INDEX[g]] for g in goal))
    d.qpos[:], d.qvel[:], d.time = saved
    mujoco.mj_forward(m, d)
    return Outcome(holds, moved, moved < C.STABLE_DIST)
