"""How a scene's objects are dropped: two layouts, one record of what is placed.

`dense_layout`, the paper's clutter, places a scene's objects one at a time.  Each one goes, by a draw:
  - on top of a flat-topped object already placed (a stack, centred or not);
  - beside an object already placed: it starts a little away along a random direction and
    slides towards it until their exact surface gap (MuJoCo's convex distance, the measure the
    ground-truth predicates use) equals a drawn target: under 2 mm (touching) or up to 6 cm;
  - anywhere free on the counter or in the open drawer.
A pose is kept only if it overlaps no object already placed.  `sparse_layout` drops objects apart
from each other on the counter, in the drawer and in stacks (fewer of them).  Physics then settles
the scene, as for every layout (`scene.random_world`).  Each layout's choices are its
`LayoutChoices`; both return (objects kept, poses (K, 4): x, y, z of the base, yaw).
"""

from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from .. import config as C
from . import kitchen, objects

PLACE_REGION_X = (0.32, 0.78)  # our choice: where objects are dropped on the counter
PLACE_REGION_Y = (-0.45, 0.45)
TRIES = 40  # our choice: draws per object before it is left out
DROP_ABOVE = 0.002  # our choice: objects are dropped 2 mm above their support


@dataclass(frozen=True)
class LayoutChoices:
    p_stack: float  # chance an object is stacked on a flat-topped one
    p_stack_centered: float  # chance a stack is centred (within 5 mm dense, exactly sparse)
    stack_width: float  # a support's half side is at least this fraction of the stacked object's radius
    flat_topped: tuple  # the families others may stand on


DENSE = LayoutChoices(0.28, 0.8, 0.5, objects.FLAT_TOPPED + objects.FLAT_TOPPED_HELD_OUT)  # our choice
SPARSE = LayoutChoices(0.2, 0.5, 0.8, objects.FLAT_TOPPED)  # our choice
P_BESIDE = 0.55  # our choice (dense): chance an object is slid beside one already placed
P_TOUCH = 0.3  # our choice (dense): chance a slid object stops touching (gap 0.3-1.5 mm)
TOUCH_GAP = (0.0003, 0.0015)  # our choice: a touching target gap (m); touching is under 2 mm
NEAR_GAP = (0.003, 0.06)  # our choice: a near-by target gap (m), up to just past NEAR_DIST
MIN_GAP = 0.0002  # our choice (dense): any two objects start at least 0.2 mm apart (no overlap)
P_IN_DRAWER = 0.25  # our choice (sparse): chance an object goes in an open drawer
STACK_JITTER = 0.3  # our choice (sparse): an uncentred stack is off by up to 0.3 of the support's radius
SPARSE_GAP = 0.005  # our choice (sparse): objects on one surface at least 5 mm apart
PARKED_Z = -50.0  # where objects not yet placed wait in the distance model


@dataclass
class Placed:
    k: int  # index in the scene's object list
    x: float
    y: float
    z: float  # height of the surface it stands on
    yaw: float
    top: float  # height of its top
    radius: float  # of its footprint's bounding circle
    flat: bool  # others may stand on it
    half_side: float  # half its smallest side: how wide a support it is


def placed(k, obj, x, y, z, yaw, choices: LayoutChoices) -> Placed:
    """The record of object k (obj) dropped at (x, y) on the surface at height z."""
    flat = obj.family in choices.flat_topped
    return Placed(k, x, y, z, yaw, z + obj.height, obj.footprint_radius, flat, 0.5 * float(min(obj.extents[:2])))


def _poses(kept: list) -> np.ndarray:
    return np.array([(p.x, p.y, p.z + DROP_ABOVE, p.yaw) for p in kept], float).reshape(-1, 4)


class GapModel:
    """The scene's objects alone, in a MuJoCo model used only to measure exact gaps."""

    def __init__(self, objs):
        root = mjcf.RootElement(model="gaps")
        for k, obj in enumerate(objs):
            body = root.worldbody.add("body", name=f"o{k}", pos=(0, 0, PARKED_Z - 5 * k))
            body.add("freejoint")
            for n, part in enumerate(obj.parts):
                mesh = objects.add_mesh(root.asset, f"o{k}_{n}", part)
                body.add("geom", type="mesh", mesh=mesh)
        self.model = mujoco.MjModel.from_xml_string(root.to_xml_string(), assets=root.get_assets())
        self.data = mujoco.MjData(self.model)
        bodies = self.model.geom_bodyid - 1  # body 0 is the world
        self.geoms = [np.nonzero(bodies == k)[0] for k in range(len(objs))]
        mujoco.mj_kinematics(self.model, self.data)

    def put(self, k, x, y, z, yaw):
        self.data.qpos[7 * k : 7 * k + 7] = (x, y, z, np.cos(yaw / 2), 0, 0, np.sin(yaw / 2))
        mujoco.mj_kinematics(self.model, self.data)

    def gap(self, a, b, distmax=0.5):
        """Exact surface distance between objects a and b (0-based), capped at distmax."""
        best = distmax
        for ga in self.geoms[a]:
            for gb in self.geoms[b]:
                best = min(best, mujoco.mj_geomDistance(self.model, self.data, int(ga), int(gb), distmax, None))
        return best


def _surface_ok(x, y, z, r, drawer_open, big_box):
    """The footprint (a circle of radius r) lies on the surface at height z, clear of the large box."""
    if z == C.COUNTER_TOP_Z:
        ok = C.COUNTER_X[0] + r < x < C.COUNTER_X[1] - r and C.COUNTER_Y[0] + r < y < C.COUNTER_Y[1] - r
        if big_box:
            (x0, x1), (y0, y1), _ = kitchen.big_box_box()
            ok = ok and not (x0 - r < x < x1 + r and y0 - r < y < y1 + r)
        return ok
    if drawer_open and z == kitchen.drawer_box(True)[2][0]:
        (x0, x1), (y0, y1), _ = kitchen.seen_drawer_box()
        return x0 + r < x < x1 - r and y0 + r < y < y1 - r
    return True  # on top of another object or the large box: checked by the caller


def _slide(gaps, k, s, start, toward, z, yaw, target, steps=12):
    """Move object k from `start` towards `toward` until its gap to object s is `target`.
    The gap shrinks by at most the distance moved, so each step of (gap - target) keeps it above."""
    p = np.array(start, float)
    unit = (np.asarray(toward) - p) / np.linalg.norm(np.asarray(toward) - p)
    for _ in range(steps):
        gaps.put(k, p[0], p[1], z, yaw)
        d = gaps.gap(k, s) - target
        if d < 2e-4:
            break
        p = p + d * unit
    return p


def _dense_draw(rng, k, obj, kept, gaps, drawer_open, big_box):
    """One draw of object k's pose in the paper's clutter (the module's docstring): (x, y, z, yaw),
    or None where it misses its surface or would not fit there."""
    r, c = obj.footprint_radius, DENSE
    drawer_z = kitchen.drawer_box(True)[2][0]
    yaw, u = rng.uniform(-np.pi, np.pi), rng.random()
    flats = [p for p in kept if p.flat and p.half_side > c.stack_width * r]
    grounded = [p for p in kept if p.z in (C.COUNTER_TOP_Z, drawer_z)]
    if flats and u < c.p_stack:
        s = flats[rng.integers(len(flats))]
        jitter = 0.005 if rng.random() < c.p_stack_centered else 0.5 * s.half_side
        x, y, z = s.x + rng.uniform(-jitter, jitter), s.y + rng.uniform(-jitter, jitter), s.top + 2 * MIN_GAP
    elif grounded and u < c.p_stack + P_BESIDE:
        s = grounded[rng.integers(len(grounded))]
        a, z, far = rng.uniform(-np.pi, np.pi), s.z, s.radius + r + 0.08
        target = rng.uniform(*(TOUCH_GAP if rng.random() < P_TOUCH else NEAR_GAP))
        start = (s.x + far * np.cos(a), s.y + far * np.sin(a))
        x, y = _slide(gaps, k, s.k, start, (s.x, s.y), z, yaw, target)
    elif drawer_open and u < c.p_stack + P_BESIDE + 0.5 * (1 - c.p_stack - P_BESIDE):
        (x0, x1), (y0, y1), _ = kitchen.drawer_box(True)
        x, y, z = rng.uniform(x0, min(x1, C.COUNTER_X[0])), rng.uniform(y0, y1), drawer_z
    else:
        x, y, z = rng.uniform(*PLACE_REGION_X), rng.uniform(*PLACE_REGION_Y), C.COUNTER_TOP_Z
        if big_box:
            (x0, x1), (y0, y1), (_, top) = kitchen.big_box_box()
            if x0 + r < x < x1 - r and y0 + r < y < y1 - r:
                z = top  # on top of the large box
    if not _surface_ok(x, y, z, r, drawer_open, big_box):
        return None
    if z < C.COUNTER_TOP_Z and obj.height > kitchen.DRAWER_DEPTH + 0.15:
        return None  # too tall for the drawer
    return x, y, z, yaw


def dense_layout(rng, objs, drawer_open, big_box):
    """Drop poses for objs in the paper's clutter; objects that find no free pose in TRIES draws
    are left out.  Returns (kept objects, poses (K, 4))."""
    gaps, kept = GapModel(objs), []
    for k, obj in enumerate(objs):
        for _ in range(TRIES):
            pose = _dense_draw(rng, k, obj, kept, gaps, drawer_open, big_box)
            if pose is None:
                continue
            gaps.put(k, *pose)
            if any(gaps.gap(k, p.k) < MIN_GAP for p in kept):
                continue
            kept.append(placed(k, obj, *pose, DENSE))
            break
        else:
            gaps.put(k, 0, 0, PARKED_Z - 5 * k, 0)
    return [objs[p.k] for p in kept], _poses(kept)


def _sparse_draw(rng, obj, kept, drawer_open, big_box):
    """One draw of a surface point for obj apart from the others: (x, y, z), or None where it
    lands on the large box's edge, in a stack that is taken, or in the drawer it does not fit."""
    r, c, u = obj.footprint_radius, SPARSE, rng.random()
    flats = [p for p in kept if p.flat and p.half_side > c.stack_width * r]  # a support wide enough
    if drawer_open and u < P_IN_DRAWER:
        (x0, x1), (y0, y1), (zf, _) = kitchen.seen_drawer_box()
        if x1 - x0 < 2 * r or y1 - y0 < 2 * r:
            return None
        return rng.uniform(x0 + r, x1 - r), rng.uniform(y0 + r, y1 - r), zf
    if flats and u < P_IN_DRAWER + c.p_stack:
        s = flats[rng.integers(len(flats))]
        jitter = 0.0 if rng.random() < c.p_stack_centered else STACK_JITTER * s.radius
        x, y, z = s.x + rng.uniform(-jitter, jitter), s.y + rng.uniform(-jitter, jitter), s.top
        if any(p.z == z and np.hypot(p.x - x, p.y - y) < p.radius + r for p in kept):
            return None
        return x, y, z
    x, y, z = rng.uniform(*PLACE_REGION_X), rng.uniform(*PLACE_REGION_Y), C.COUNTER_TOP_Z
    if big_box:
        (x0, x1), (y0, y1), (_, top) = kitchen.big_box_box()
        if x0 - r < x < x1 + r and y0 - r < y < y1 + r:
            if not (x0 + r < x < x1 - r and y0 + r < y < y1 - r):
                return None
            z = top  # on top of the big box
    return x, y, z


def sparse_layout(rng, n, make, drawer_open, big_box):
    """Objects make(0), ..., make(n - 1) apart from each other on the counter, in the drawer and in
    stacks; one left out where TRIES draws find it no place.  Returns (objects, poses (K, 4))."""
    objs, kept = [], []
    for k in range(n):
        obj = make(k)
        r, yaw = obj.footprint_radius, rng.uniform(-np.pi, np.pi)
        for _ in range(TRIES):
            at = _sparse_draw(rng, obj, kept, drawer_open, big_box)
            if at is None:
                continue
            x, y, z = at
            if any(abs(p.z - z) < 1e-6 and np.hypot(p.x - x, p.y - y) < p.radius + r + SPARSE_GAP for p in kept):
                continue
            if z != C.COUNTER_TOP_Z and z < C.COUNTER_TOP_Z and obj.height > kitchen.DRAWER_DEPTH + 0.15:
                continue
            kept.append(placed(k, obj, x, y, z, yaw, SPARSE))
            objs.append(obj)
            break
    return objs, _poses(kept)
