"""The order in which pick and place tries the planner's placements, and why.

The planner ranks its feasible placements by Eq. 1's cost (PlanResult.ranked).  The arm then tries
them in this order, each set on the surface seen under it (seen_scene.on_surface: the planner's
height is only as sharp as f, and the camera may not see an object's lowest part):

1. as planned, those that keep PLACE_MARGIN from the other objects' points and the kitchen's walls
   (`clearance`) and hold a directional goal by that much on the clouds (`goal_slack`): the object
   shifts in the hand by up to ~1 cm as the fingers close, so a placement touching the anchor can
   catch it on the way down, and one at the edge of "right of" can end past it;
2. turned by each of PLACE_TURNS (`turned_placements`), where the turn still keeps both margins and
   what the camera saw holds it up: a side grasp behind a tall object may reach it turned (computed
   only when none of the first group is reachable);
3. as planned, those where only the goal holds by the margin, then the rest, the largest slack
   first: the goal's slack counts before the clearance, since ending past the goal is the surer failure.

Placements whose boxes, as seen, overlap the anchor's along the goal's axis (the goal's rule fails
on the clouds themselves) are left out: executing one is a planned failure.  Goals that ask for
contact (CONTACT_PREDICATES) keep the planner's order.
"""

import itertools

import numpy as np
import torch
from scipy.spatial import cKDTree

from .. import config as C
from ..planning import seen_scene as S
from ..world import predicates as P
from ..world.transform import motion, place

PLACE_TRIES = 10  # our choice: the planner's best placements tried, at most (the next when the arm cannot reach one)
PLACE_TURNS = (
    1.5708,
    -1.5708,
    0.7854,
    -0.7854,
)  # (quarter and eighth turns, rad, to 4 decimals) our choice: where no placement is reachable as planned, try it
# turned +-90 and +-45 degrees (the hand turns with the object, so it comes in from another side)
PLACE_MARGIN = 0.01  # our choice: placements 1 cm or more from the other objects' points are tried first
HIDDEN_FAR = 0.013  # our choice: a cloud's box misses up to 1.3 cm of an object's far side (+x, away from the camera)
# for 90% of objects (median 3 mm; measured on 60 evaluation scenes, 301 objects)
HIDDEN_SIDE = 0.006  # our choice: ... and up to 6 mm of its side facing away from the camera in y, for 90%
# of objects (median 1.8 mm; 60 evaluation scenes, 317 objects)
MARGIN_ABOVE = 0.005  # our choice: clearance counts the points more than 5 mm above the placed object's bottom
WALL_ABOVE = 0.04  # our choice: ... and the kitchen's parts (the large box, drawer walls) that rise 4 cm above it
# (past the planner's height error, SUPPORT_TOL: the surface it stands on is not a wall)
CONTACT_PREDICATES = ("touching", "above", "below", "centered")  # goals whose placements may touch the anchor


def clearance(placed, others, walls=None):
    """Smallest horizontal distance from the placed query cloud to the other objects' points that rise
    above its bottom (inf if none). Horizontal, because the camera sees the tops and fronts of things:
    a box's top face marks its footprint, while its back face is hidden. walls: the kitchen's points
    (label 0), of which those rising WALL_ABOVE above the placed bottom count too (an object set down
    beside the large box can shift in the hand onto its top edge, and fall)."""
    bottom = placed[:, 2].min()
    near = [others[others[:, 2] > bottom + MARGIN_ABOVE]]
    if walls is not None:
        near.append(walls[walls[:, 2] > bottom + WALL_ABOVE])
    near = np.concatenate(near)
    if len(near) == 0:
        return float("inf")
    return float(cKDTree(near[:, :2]).query(placed[:, :2], k=1)[0].min())


def goal_slack(placed, anchor, goal, grow=0.0, far=HIDDEN_FAR, side=HIDDEN_SIDE):
    """How far (m) the placed cloud's box clears the anchor cloud's box along each directional goal's
    axis (the ground-truth rule asks for a gap there), and how far the boxes' centres are inside the
    rule's range and on its side of the diagonal: the smallest over the goal; inf if none is
    directional. A cloud's box misses the faces turned away from the camera, so each box is taken
    `far` further on its far side (+x: the camera looks along +x), and `side` further on the side
    facing away from the camera in y: "behind" must clear the anchor's unseen back, "in front of"
    the query's (far=side=0: the boxes as seen). grow: the placed box is taken this much wider on
    every side (a turned object's unseen side may face any way)."""

    def box(x, g):
        lo, hi = x.min(0) - g, x.max(0) + g
        hi[0] += far
        if (lo[1] + hi[1]) / 2 < C.CAMERA_POS[1]:
            lo[1] -= side
        else:
            hi[1] += side
        return lo, hi

    (lo_i, hi_i), (lo_j, hi_j) = box(placed, grow), box(anchor, 0.0)
    gaps = {
        "left_of": lo_i[1] - hi_j[1],
        "right_of": lo_j[1] - hi_i[1],
        "in_front_of": lo_j[0] - hi_i[0],
        "behind": lo_i[0] - hi_j[0],
    }
    # the rule's other two conditions, as distances: the boxes' centres within DIRECTION_RANGE, and
    # on the goal's side of the diagonal (|dy| >= |dx| for left and right)
    d = np.abs((lo_i + hi_i) / 2 - (lo_j + hi_j) / 2)
    in_range = P.DIRECTION_RANGE - float(np.hypot(d[0], d[1]))
    lateral = float(d[1] - d[0]) / np.sqrt(2)
    side_of = {"left_of": lateral, "right_of": lateral, "in_front_of": -lateral, "behind": -lateral}
    return min([min(float(gaps[p]), in_range, side_of[p]) for p in goal if p in gaps], default=float("inf"))


def by_margin(deltas, cloud, others, o_j, goal, anchor, split=False, walls=None):
    """The planner's placements in three groups: first those keeping PLACE_MARGIN from the other
    objects (and the kitchen's walls, see clearance) with the goal holding by that much on the clouds
    (goal_slack); then those where only the goal holds by that much (both in the planner's order);
    then the rest, the largest slack first. The object shifts in the hand by up to ~1 cm as the
    fingers close, so a placement touching the anchor can catch it on the way down, and one at the
    edge of "right of" can end past it; the second is the surer failure, so the goal's slack counts
    first. Placements whose boxes, as seen, overlap the anchor's along the goal's axis (the goal's
    rule fails on the clouds themselves, goal_slack with far=side=0 below 0) are left out: executing
    one is a planned failure. Goals that ask for contact keep the order. split: return the three
    groups instead of one list."""
    if any(p in CONTACT_PREDICATES for p in goal):
        return (list(deltas), [], []) if split else list(deltas)
    placed = [cloud @ M[:3, :3].T + M[:3, 3] for M in (motion(d, cloud.mean(0), o_j) for d in deltas)]
    slack = [goal_slack(x, anchor, goal) for x in placed]
    fails = [goal_slack(x, anchor, goal, far=0.0, side=0.0) < 0 for x in placed]
    clear = [clearance(x, others, walls) >= PLACE_MARGIN for x in placed]
    group = [0 if s >= PLACE_MARGIN and c else 1 if s >= PLACE_MARGIN else 2 for s, c in zip(slack, clear)]
    rest = sorted((k for k, g in enumerate(group) if g == 2 and not fails[k]), key=lambda k: -slack[k])
    groups = [[d for d, k in zip(deltas, group) if k == g] for g in (0, 1)] + [[deltas[k] for k in rest]]
    return groups if split else [d for g in groups for d in g]


def turned(delta, angle):
    """delta with the object turned `angle` (rad) further about its vertical axis."""
    out = np.array(delta, dtype=float)
    out[3] = np.arctan2(np.sin(out[3] + angle), np.cos(out[3] + angle))
    return out


def turned_placements(deltas, cloud, others, o_j, goal, anchor, seen, foot, ring, hidden, walls=None):
    """Yields (delta, k, angle): the planner's placements (k: rank) turned by each of PLACE_TURNS,
    set on the surface seen there, that still hold a directional goal with PLACE_MARGIN to spare,
    keep that margin from the other objects (and walls) and stand on what the camera saw (one batched
    support check). The cloud is one view, so its unseen side (HIDDEN_FAR) is allowed for on every side.
    Tried when the hand or arm cannot reach any placement as planned: a side grasp behind a tall
    object may reach it turned. Nothing is computed until the first one is asked for."""
    if any(p in CONTACT_PREDICATES for p in goal):
        return
    o_i = cloud.mean(0)
    rows = []
    for k, d in enumerate(deltas):
        for angle in PLACE_TURNS:
            dt = S.on_surface(seen, turned(d, angle), foot, o_i, o_j, hidden)
            M = motion(dt, o_i, o_j)
            x = cloud @ M[:3, :3].T + M[:3, 3]
            if (
                goal_slack(x, anchor, goal, grow=HIDDEN_FAR) >= PLACE_MARGIN
                and clearance(x, others, walls) >= PLACE_MARGIN + HIDDEN_FAR
            ):
                rows.append((dt, k, angle))
    if not rows:
        return
    t = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)
    batch = t(np.stack([r[0] for r in rows]))
    ok = S.held_up(seen, *(place(t(f), t(o_j), batch, o_i=t(o_i)) for f in (foot, ring)))
    yield from (r for r, good in zip(rows, ok.tolist()) if good)


def with_unseen_back(points, far=HIDDEN_FAR):
    """A cloud with its far side filled in: the points again, far and far / 2 further from the camera
    in x (it looks along +x and does not see an object's back; goal_slack allows for it the same way)."""
    return np.concatenate([points + [d, 0.0, 0.0] for d in (0.0, far / 2, far)]) if len(points) else points


def placement_order(result, view, goal):
    """(delta, rank, turn) in the order the arm tries them (this module's docstring), each set on the
    surface seen under it; rank: the placement's place in the planner's ranking, turn: radians."""
    ranked = result.ranked(PLACE_TRIES)
    rank_of = lambda d: next(k for k, x in enumerate(ranked) if x is d)  # noqa: E731
    o_i = view.cloud.mean(0)
    sure, close, rest = by_margin(
        ranked, view.cloud, view.others, result.o_j, goal, view.anchor, split=True, walls=view.walls
    )
    as_planned = lambda ds: (
        (S.on_surface(view.seen, d, view.foot, o_i, result.o_j, view.unseen_foot), rank_of(d), 0.0)  # noqa: E731
        for d in ds
    )
    return itertools.chain(
        as_planned(sure),
        turned_placements(
            ranked,
            view.cloud,
            view.others,
            result.o_j,
            goal,
            view.anchor,
            view.seen,
            view.foot,
            view.ring,
            view.unseen_foot,
            view.walls,
        ),
        as_planned(close + rest),
    )
