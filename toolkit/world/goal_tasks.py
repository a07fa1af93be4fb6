"""Tasks beyond the paper's one query and one anchor (ours): a goal over several anchors, and an
arrangement of steps carried out one after another.

    GoalTask       a query and terms [(goal, anchor), ...] that must all hold (`eval goals`)
    SequenceTask   steps [(query, [(goal, anchor), ...]), ...] executed in order (`eval sequence`)
    pose_exists    whether some pose of the query on the counter or the open drawer's floor, at
                   any of EXIST_YAWS turns, meets every term by ground truth

Scenes are built as the paper's tasks are (the object set's novel objects, world.tasks); queries
and anchors are visible objects standing on a surface, neither carrying nor carried, and a query
is one the hand can take (object_sets.can_be_query).  The same seed gives the same task.
"""

from dataclasses import dataclass

import mujoco
import numpy as np

from .. import config as C
from . import kitchen, object_sets, seeds
from . import predicates as P
from . import scene as W
from .sensing import Observation, Sensor
from .tasks import reachable_goals

P_NEAR_TERM = 0.5  # our choice: chance a two-term goal's second term is "near" (else a direction)
GOAL_DRAWS = 8  # our choice: draws of a two-term goal until one can be met
EXIST_GRID = 0.02  # our choice: pose_exists tries the counter and the open drawer on a 2 cm grid ...
EXIST_CHECKS = 40  # ... and checks up to 40 of the poses that pass the box rules on exact geometry ...
EXIST_YAWS = 12  # ... at the query's own yaw and turned in 30-degree steps (the planner turns it too)


@dataclass
class GoalTask:
    world: W.World
    obs: Observation
    query: int
    terms: list  # [(goal tuple, anchor id), ...]
    seed: int
    exists: bool  # pose_exists: some pose on the counter or in the open drawer meets every term


@dataclass
class SequenceTask:
    world: W.World
    obs: Observation
    steps: list  # [(query id, [(goal tuple, anchor id), ...]), ...]
    seed: int


def _scene(seed, n_objects, drawer_open, layout, object_set):
    rng = seeds.rng("goal task", seed)
    names = tuple(rng.choice(object_sets.task_objects(object_set), n_objects, replace=False))
    world = W.random_world(
        seeds.goal_world(seed), held_out=names, n_objects=n_objects, drawer_open=drawer_open, layout=layout
    )
    with Sensor(world) as s:
        obs = s.observe(noise=True, rng=seeds.rng("view noise", seed))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    gt = P.ground_truth(world, pairs)
    stacked = {k for (i, j), row in zip(pairs, gt) if row[P.INDEX["above"]] for k in (i, j)}
    free = sorted({i for i, _ in pairs} - stacked)
    return rng, world, obs, free


def _takeable(world, ids) -> list:
    return [k for k in ids if object_sets.can_be_query(world.spec.objects[k - 1])]


def _centroid(obs, k):
    return obs.points[obs.labels == k].mean(0)


def make_goal_task(seed: int, layout: str = C.LAYOUT, object_set: str = C.OBJECT_SET) -> GoalTask:
    """A query, and two terms over two anchors: a direction from the first anchor, and "near" or a
    direction from the second.  Up to GOAL_DRAWS draws of the three objects and the terms, as an
    operator would pick a goal that can be met; the first that pose_exists accepts is kept (else
    the last, with exists False)."""
    for t in range(seeds.GOAL_TRIES):
        rng, world, obs, free = _scene(seeds.goal_scene(seed, t), 5, None, layout, object_set)
        if len(free) >= 3 and _takeable(world, free):
            break
    else:
        raise RuntimeError(f"goal task {seed}: no scene with three free visible objects")
    terms = None
    for _ in range(GOAL_DRAWS):
        q, a1, a2 = (int(k) for k in rng.choice(free, 3, replace=False))
        if not _takeable(world, [q]):
            continue  # (a draw spent: the hand cannot take this query)
        d1 = reachable_goals(_centroid(obs, a1))
        terms = [((d1[rng.integers(len(d1))],), a1)]
        if rng.random() < P_NEAR_TERM:
            terms.append((("near",), a2))
        else:
            d2 = reachable_goals(_centroid(obs, a2))
            terms.append(((d2[rng.integers(len(d2))],), a2))
        exists = pose_exists(world, q, terms)
        if exists:
            break
    if terms is None:
        raise RuntimeError(f"goal task {seed}: no draw of a query the hand can take")
    return GoalTask(world, obs, q, terms, seed, exists)


def make_sequence_task(
    seed: int, steps: int = 2, layout: str = C.LAYOUT, object_set: str = C.OBJECT_SET
) -> SequenceTask:
    """`steps` steps on the counter (drawer closed), each a direction from one anchor.  A later step
    moves neither an earlier step's query nor its anchor, so no step needs to undo another."""
    for t in range(seeds.GOAL_TRIES):
        scene_seed = seeds.goal_scene(seed, t, sequence=True)
        rng, world, obs, free = _scene(scene_seed, max(steps + 2, 4), False, layout, object_set)
        if len(free) >= steps + 1 and len(_takeable(world, free)) >= steps:
            break
    else:
        raise RuntimeError(f"sequence task {seed}: too few free visible objects")
    queries = [int(k) for k in rng.choice(_takeable(world, free), steps, replace=False)]
    plan = []
    for n, q in enumerate(queries):
        anchors = [k for k in free if k not in queries[n:]]  # not moved from here on
        a = int(anchors[rng.integers(len(anchors))])
        d = reachable_goals(_centroid(obs, a))
        plan.append((q, [((d[rng.integers(len(d))],), a)]))
    return SequenceTask(world, obs, plan, seed)


def _box_rules(lo, hi, boxes, terms):
    """For (M,) candidate boxes lo/hi (M, 3), whether each term's predicates other than near and
    touching hold by the ground-truth box rules (gap set aside)."""
    ok = np.ones(len(lo), bool)
    for goal, a in terms:
        lo_j, hi_j = boxes[a]
        c_j = (lo_j + hi_j) / 2
        for m in np.nonzero(ok)[0]:
            r = P.relations(lo[m], hi[m], (lo[m] + hi[m]) / 2, lo_j, hi_j, c_j, np.inf, P.GROUND_TRUTH)
            ok[m] = all(r[P.INDEX[g]] for g in goal if g not in ("near", "touching"))
    return ok


def _support_shifts(world: W.World, v: np.ndarray) -> np.ndarray:
    """(M, 3) translations that stand the vertices v (as they are turned) on a flat support, on an EXIST_GRID
    grid: the counter (5 cm in from its edges), and the open drawer's floor where it is out from
    under the counter (the footprint inside)."""
    lo, hi = v.min(0), v.max(0)
    c0, half = (lo + hi) / 2, (hi - lo) / 2
    rects = [
        (
            (C.COUNTER_X[0] + 0.05, C.COUNTER_X[1] - 0.05),
            (C.COUNTER_Y[0] + 0.05, C.COUNTER_Y[1] - 0.05),
            C.COUNTER_TOP_Z,
        )
    ]
    if world.spec.drawer_open:
        (x0, x1), (y0, y1), (floor, _) = kitchen.seen_drawer_box()
        rects.append(((x0 + half[0], x1 - half[0]), (y0 + half[1], y1 - half[1]), floor))
    out = []
    for (x0, x1), (y0, y1), z in rects:
        gx, gy = (g.ravel() for g in np.meshgrid(np.arange(x0, x1, EXIST_GRID), np.arange(y0, y1, EXIST_GRID)))
        out.append(np.c_[gx - c0[0], gy - c0[1], np.full(len(gx), z + 0.001 - lo[2])])
    return np.concatenate(out)


def _turned(world: W.World, query: int, yaw: float) -> tuple:
    """The query's vertices and its body's qpos (position, quaternion w-x-y-z) turned by `yaw`
    about the vertical through its body origin."""
    from scipy.spatial.transform import Rotation

    adr = world.object_qpos_adr(query)
    pos, quat = world.data.qpos[adr : adr + 3].copy(), world.data.qpos[adr + 3 : adr + 7].copy()
    Rz = Rotation.from_euler("z", yaw)
    v = Rz.apply(world.object_vertices(query) - pos) + pos
    x, y, z, w = (Rz * Rotation.from_quat(np.r_[quat[1:], quat[0]])).as_quat()
    return v, pos, np.array([w, x, y, z])


def _screened(world: W.World, v: np.ndarray, boxes: dict, query: int, terms: list) -> tuple:
    """The grid's translations of the query's vertices v (_support_shifts), and the indices of those
    whose footprint box overlaps no other object's (nor the large box's) and that meet every term by
    the box rules."""
    shift = _support_shifts(world, v)
    lo, hi = v.min(0) + shift, v.max(0) + shift
    clear = np.ones(len(lo), bool)
    for k, (olo, ohi) in boxes.items():  # footprint boxes overlapping another object's: not a free pose
        if k != query:
            clear &= ~((lo[:, 0] < ohi[0]) & (olo[0] < hi[:, 0]) & (lo[:, 1] < ohi[1]) & (olo[1] < hi[:, 1]))
    if world.spec.big_box:
        (x0, x1), (y0, y1), _ = kitchen.big_box_box()
        clear &= ~((lo[:, 0] < x1) & (x0 < hi[:, 0]) & (lo[:, 1] < y1) & (y0 < hi[:, 1]))
    cand = np.nonzero(clear)[0]
    return shift, cand[_box_rules(lo[cand], hi[cand], boxes, terms)]


def pose_exists(world: W.World, query: int, terms: list, rng=None) -> bool:
    """Whether the query, moved on the counter or the open drawer's floor (its own yaw or turned in
    EXIST_YAWS steps, on an EXIST_GRID grid), meets every term by ground truth while touching into
    no object.  Box rules screen the grid; exact geometry decides.  The world is restored."""
    rng = rng or np.random.default_rng(0)
    d = world.data
    saved = d.qpos.copy()
    verts = {k: world.object_vertices(k) for k in range(1, world.n_objects + 1)}
    boxes = {k: (x.min(0), x.max(0)) for k, x in verts.items()}
    others = [k for k in boxes if k != query]
    found = False
    for yaw in 2 * np.pi * np.arange(EXIST_YAWS) / EXIST_YAWS:
        v, start, quat = _turned(world, query, yaw)
        shift, cand = _screened(world, v, boxes, query, terms)
        for m in rng.permutation(cand)[:EXIST_CHECKS]:
            world.set_object_pose(query, start + shift[m], quat)
            if P.goal_holds(world, query, terms) and all(P.surface_gap(world, query, k) > 0 for k in others):
                found = True
                break
        d.qpos[:] = saved
        mujoco.mj_forward(world.model, d)
        if found:
            break
    return found
