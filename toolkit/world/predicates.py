"""The ten predicates rho_ij for ordered pairs (query i, anchor j).

One set of rules, fed twice: with the simulator's exact state (ground truth:
mesh bounding boxes and MuJoCo's exact surface distances) and with the
segmented point clouds alone (the paper's rule-based baseline, section 3.2).
Thresholds live in config.py.
"""

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial import cKDTree

from .. import config as C

TOUCH_DIST = 0.002  # our choice: touching is a surface gap under 2 mm (exact meshes)
CENTERED_DIST = 0.01  # our choice: centred when centres are within 1 cm in xy
ALIGNED_DIST = 0.01  # our choice: aligned when centres line up within 1 cm along x or y
ALIGNED_RANGE = 0.35  # ... and lie within 35 cm of each other
DIRECTION_RANGE = 0.5  # our choice: directional relations only within 50 cm (xy centre distance)
ABOVE_TOL = 0.01  # our choice: i above j if i's bottom is within 1 cm of j's top or higher, xy overlapping
SAME_LEVEL_TOL = 0.03  # our choice: directional relations need bottoms within 3 cm (same surface)

PREDICATES = C.PREDICATES
INDEX = {p: i for i, p in enumerate(PREDICATES)}


@dataclass
class Thresholds:
    near: float
    touching: float
    centered: float
    aligned: float | None  # None: the rule set has no "aligned" (the baseline)


GROUND_TRUTH = Thresholds(C.NEAR_DIST, TOUCH_DIST, CENTERED_DIST, ALIGNED_DIST)
BASELINE = Thresholds(C.BASE_NEAR, C.BASE_TOUCH, C.BASE_CENTERED, None)


def relations(lo_i, hi_i, c_i, lo_j, hi_j, c_j, gap, th):
    """Ten booleans from two boxes (lo, hi), two centres and the surface gap between the objects."""
    d = c_i - c_j
    overlap_xy = (lo_i[0] < hi_j[0]) and (lo_j[0] < hi_i[0]) and (lo_i[1] < hi_j[1]) and (lo_j[1] < hi_i[1])
    above = overlap_xy and lo_i[2] >= hi_j[2] - ABOVE_TOL
    below = overlap_xy and lo_j[2] >= hi_i[2] - ABOVE_TOL
    level = abs(lo_i[2] - lo_j[2]) < SAME_LEVEL_TOL and np.hypot(d[0], d[1]) < DIRECTION_RANGE
    lateral = abs(d[1]) >= abs(d[0])
    left = level and lateral and lo_i[1] > hi_j[1]
    right = level and lateral and hi_i[1] < lo_j[1]
    front = level and not lateral and hi_i[0] < lo_j[0]
    behind = level and not lateral and lo_i[0] > hi_j[0]
    dxy = np.hypot(d[0], d[1])
    centered = dxy < th.centered
    aligned = th.aligned is not None and not centered and dxy < ALIGNED_RANGE and min(abs(d[0]), abs(d[1])) < th.aligned
    return np.array([left, right, front, behind, above, below, gap < th.near, gap < th.touching, centered, aligned])


def _geom_groups(world):
    return [np.nonzero(world.geom_label == k)[0] for k in range(1, world.n_objects + 1)]


def surface_gap(world, i, j, groups=None, distmax=0.2):
    """Exact distance between objects i and j (MuJoCo convex collision distance, 1-based ids)."""
    groups = groups or _geom_groups(world)
    best = distmax
    for a in groups[i - 1]:
        for b in groups[j - 1]:
            best = min(best, mujoco.mj_geomDistance(world.model, world.data, int(a), int(b), distmax, None))
    return best


def ground_truth(world, pairs: list) -> np.ndarray:
    """(P, 10) bool ground-truth predicates for ordered pairs (i, j) of 1-based object ids."""
    groups = _geom_groups(world)
    boxes = {}
    for k in {k for p in pairs for k in p}:
        v = world.object_vertices(k)
        lo, hi = v.min(0), v.max(0)
        boxes[k] = (lo, hi, (lo + hi) / 2)
    gaps = {}
    out = np.zeros((len(pairs), len(PREDICATES)), bool)
    for n, (i, j) in enumerate(pairs):
        key = (min(i, j), max(i, j))
        if key not in gaps:
            gaps[key] = surface_gap(world, i, j, groups)
        out[n] = relations(*boxes[i], *boxes[j], gaps[key], GROUND_TRUTH)
    return out


def goal_holds(world, query: int, terms) -> bool:
    """Every (goal, anchor) term holds now for the query, by ground truth: each goal's predicates of
    (query, anchor)."""
    truth = ground_truth(world, [(query, a) for _, a in terms])
    return bool(all(row[INDEX[p]] for row, (goal, _) in zip(truth, terms) for p in goal))


def baseline(clouds: dict, pairs: list) -> np.ndarray:
    """(P, 10) rule-based predicates from segmented point clouds only (dict id -> (N, 3))."""
    boxes, trees = {}, {}
    for k in {k for p in pairs for k in p}:
        x = np.asarray(clouds[k], float)
        boxes[k] = (x.min(0), x.max(0), x.mean(0))
        trees[k] = cKDTree(x)
    out = np.zeros((len(pairs), len(PREDICATES)), bool)
    for n, (i, j) in enumerate(pairs):
        gap = trees[i].query(np.asarray(clouds[j], float), k=1, distance_upper_bound=1.0)[0].min()
        out[n] = relations(*boxes[i], *boxes[j], gap, BASELINE)
    return out


def visible_pairs(labels: np.ndarray, n_objects: int) -> list:
    """Ordered pairs (i, j), i != j, of objects with at least MIN_VISIBLE_POINTS points."""
    counts = np.bincount(labels[labels > 0], minlength=n_objects + 1)
    vis = [k for k in range(1, n_objects + 1) if counts[k] >= C.MIN_VISIBLE_POINTS]
    return [(i, j) for i in vis for j in vis if i != j]


def outcome_text(goal_holds: bool, moved: float) -> str:
    """How a placement did after settling, in words: "goal holds, moved 1.2 cm" or, past the
    stability threshold, "goal holds, but not stable: moved 11.7 cm"."""
    if moved is None or moved != moved:  # NaN: nothing was placed
        return "not placed"
    holds = "goal holds" if goal_holds else "goal does not hold"
    if moved >= C.STABLE_DIST:
        return f"{holds}, {'but ' if goal_holds else ''}not stable: moved {100 * moved:.2g} cm"
    return f"{holds}, moved {100 * moved:.2g} cm"
