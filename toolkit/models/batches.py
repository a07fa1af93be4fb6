"""Training and evaluation examples built from dataset scenes (world-frame clouds -> model frames)."""

from dataclasses import dataclass

import numpy as np
import torch

from .. import config as C
from ..world import dataset
from ..world import predicates as P
from ..world.kitchen import big_box_box, drawer_box
from ..world.occlusion import hidden_by
from ..world.sensing import Camera
from ..world.transform import rotz
from .networks import contact_region, local_region, resample

# our choice: an edge negative (train --edge-negatives) has its centre 0.5-4 cm past the edge of its
# support (the counter, the drawer, the large box's top) ...
EDGE_PAST = (0.005, 0.04)
EDGE_MAX = 0.4  # ... where an edge lies within 40 cm (32 directions tried; else a paper negative)
EDGE_LEVEL = 0.02  # ... an object stands on a support when its bottom is within 2 cm of its height
MOVED_RADIUS = 0.35  # our choice: a moved pair (moved_batch) lies 0-35 cm (uniform, horizontally) from the anchor ...
MOVED_DZ = 0.015  # ... its bottom on the anchor's level, give or take N(0, 1.5 cm)


@dataclass
class Scene:
    points: torch.Tensor  # (S, 3) scene cloud
    labels: torch.Tensor  # (S,)
    objects: dict  # id -> (M, 3) object cloud
    pairs: np.ndarray  # (P, 2)
    predicates: np.ndarray  # (P, 10) bool
    hulls: dict = None  # id -> (H, 3) convex hull vertices of the exact mesh
    drawer_open: bool = False
    big_box: bool = False
    camera: object = None  # sensing.Camera the scene was seen from (for occlusion.hidden_by)


def to_scene(rec):
    objs = {}
    for k in np.unique(rec["obj_labels"]):
        x = rec["obj_points"][rec["obj_labels"] == k]
        if len(x) >= C.MIN_VISIBLE_POINTS:
            objs[int(k)] = torch.from_numpy(np.ascontiguousarray(x, np.float32))
    keep = np.random.default_rng(0).permutation(len(rec["points"]))[: C.SCENE_KEEP]  # fewer points: faster regions
    hulls = None
    if "hull_points" in rec:
        hulls = {
            int(k): torch.from_numpy(np.ascontiguousarray(rec["hull_points"][rec["hull_labels"] == k], np.float32))
            for k in np.unique(rec["hull_labels"])
        }
    camera = Camera(rec["cam_K"], rec["cam_pos"], rec["cam_R"], C.IMAGE_W, C.IMAGE_H) if "cam_K" in rec else None
    return Scene(
        torch.from_numpy(rec["points"][keep]),
        torch.from_numpy(rec["labels"][keep].astype(np.int64)),
        objs,
        rec["pairs"].astype(int),
        rec["predicates"].astype(bool),
        hulls,
        bool(rec.get("drawer_open", False)),
        bool(rec.get("big_box", False)),
        camera,
    )


def relation_batch(scenes, index, gen):
    """index: list of (scene, pair row). Returns the inputs and targets of p_rho and pi."""
    xi, xj, xi_own, xz, rho_in, rho, delta = [], [], [], [], [], [], []
    for s, r in index:
        sc = scenes[s]
        i, j = sc.pairs[r]
        ci, cj = sc.objects[i], sc.objects[j]
        oi, oj = ci.mean(0), cj.mean(0)
        a, b = resample(ci, C.OBJ_POINTS, gen), resample(cj, C.OBJ_POINTS, gen)
        theta = (torch.rand(1, generator=gen) * 2 - 1) * np.pi
        xi.append(a - oj)
        xj.append(b - oj)
        xi_own.append((a - oi) @ rotz(-theta)[0].T)
        rest = sc.points[sc.labels != i]
        xz.append(local_region(rest, oj[None], C.SCENE_POINTS_MODEL, gen)[0])
        truth = torch.from_numpy(sc.predicates[r].astype(np.float32))
        rho.append(truth)
        rho_in.append(truth * (torch.rand(truth.shape, generator=gen) < 0.5))
        delta.append(torch.cat([oi - oj, theta]))
    st = torch.stack
    return st(xi), st(xj), st(xi_own), st(xz), st(rho_in), st(rho), st(delta)


MOVED_MASK = torch.ones(len(P.PREDICATES))
MOVED_MASK[[P.INDEX["near"], P.INDEX["touching"]]] = 0  # these need surface distances, not boxes


def moved_truth(vi, vj, oi, R, t):
    """The ground-truth predicates (near and touching left false) of hull vi moved by p -> R (p - oi) + t,
    against hull vj where it stands."""
    v = ((vi - oi) @ R.T + t).numpy()
    w = vj.numpy()
    lo_i, hi_i, lo_j, hi_j = v.min(0), v.max(0), w.min(0), w.max(0)
    return P.relations(lo_i, hi_i, (lo_i + hi_i) / 2, lo_j, hi_j, (lo_j + hi_j) / 2, 1.0, P.GROUND_TRUTH)


def moved_batch(scenes, index, gen):
    """p_rho's inputs and targets with the query moved elsewhere, the way the planner moves it: the
    query's cloud (as seen where it stood) turned about its centroid and set at o_j + delta. The
    targets come from its hull moved the same way, by the ground-truth rules; near and touching
    need surface distances, so they are masked. Returns xi, xj, rho, mask."""
    xi, xj, rho = [], [], []
    for s, r in index:
        sc = scenes[s]
        i, j = sc.pairs[r]
        ci, cj, vi, vj = sc.objects[i], sc.objects[j], sc.hulls[i], sc.hulls[j]
        oi, oj = ci.mean(0), cj.mean(0)
        u = torch.rand(4, generator=gen)  # (u[3] is unused; drawn so the shipped model reproduces)
        ang, rad, yaw = u[0] * 2 * np.pi, u[1] * MOVED_RADIUS, (u[2] * 2 - 1) * np.pi
        level = (oi[2] - vi[:, 2].min()) - (oj[2] - vj[:, 2].min())  # the two bottoms at one height
        dz = level + MOVED_DZ * torch.randn(1, generator=gen)[0]
        R = rotz(yaw[None])[0]
        t = oj + torch.stack([rad * torch.cos(ang), rad * torch.sin(ang), dz])
        a, b = resample(ci, C.OBJ_POINTS, gen), resample(cj, C.OBJ_POINTS, gen)
        truth = moved_truth(vi, vj, oi, R, t)
        xi.append((a - oi) @ R.T + t - oj)
        xj.append(b - oj)
        rho.append(torch.from_numpy(truth.astype(np.float32)))
    st = torch.stack
    return st(xi), st(xj), st(rho), MOVED_MASK.expand(len(index), -1)


def supports(sc):
    """The kitchen's flat supports in this scene, from its known geometry: (x0, x1, y0, y1, z) each,
    and the large box's footprint (x0, x1, y0, y1), which is no support at the counter's level."""
    out, box = [(*C.COUNTER_X, *C.COUNTER_Y, C.COUNTER_TOP_Z)], None
    if sc.big_box:
        (x0, x1), (y0, y1), (_, top) = big_box_box()
        box = (x0, x1, y0, y1)
        out.append((*box, top))
    if sc.drawer_open:
        (x0, x1), (y0, y1), (zf, _) = drawer_box(True)
        out.append((x0, x1, y0, y1, zf))
    return out, box


def _exit(c, u, rect):
    """How far along u (unit, 2D) the point c leaves the rectangle it is inside, and across which axis."""
    return min((((rect[2 * a + 1] if u[a] > 0 else rect[2 * a]) - c[a]) / u[a], a) for a in (0, 1) if abs(u[a]) > 1e-9)


def _entry(c, u, rect):
    """How far along u the point c enters the rectangle (inf if it never does), and across which axis."""
    lo, hi, axis = 0.0, float("inf"), 0
    for a in (0, 1):
        r0, r1 = rect[2 * a], rect[2 * a + 1]
        if abs(u[a]) < 1e-9:
            if not r0 <= c[a] <= r1:
                return float("inf"), 0
            continue
        t0, t1 = sorted(((r0 - c[a]) / u[a], (r1 - c[a]) / u[a]))
        if t0 > lo:
            lo, axis = t0, a
        hi = min(hi, t1)
    return (lo, axis) if lo <= hi else (float("inf"), 0)


def _outside(p, rect):
    """How far the point p lies outside the rectangle along one axis (negative: inside, by so much)."""
    return max(rect[0] - p[0], p[0] - rect[1], rect[2] - p[1], p[1] - rect[3])


def support_under(sc, k):
    """The kitchen support object k stands on, its centre (of its hull's box) and the large box's
    footprint (`supports`), or None (a stack)."""
    h = None if sc.hulls is None else sc.hulls.get(k)
    if h is None:
        return None
    c = ((h.min(0).values + h.max(0).values) / 2).tolist()
    bottom = float(h[:, 2].min())
    rects, box = supports(sc)
    under = [r for r in rects if abs(r[4] - bottom) < EDGE_LEVEL and r[0] <= c[0] <= r[1] and r[2] <= c[1] <= r[3]]
    return (under[0], c, box) if under else None


def edge_shift(sc, k, gen):
    """Ours: a horizontal shift that carries object k's centre just past the edge of the kitchen
    support it stands on (EDGE_PAST), or into the large box: it would tip or fall.  None when it
    stands on no kitchen support (a stack), or no edge lies within EDGE_MAX in 32 directions."""
    found = support_under(sc, k)
    if found is None:
        return None
    rect, c, box = found
    for _ in range(32):
        a = float(torch.rand(1, generator=gen)) * 2 * np.pi
        u = (np.cos(a), np.sin(a))
        t, axis = _exit(c, u, rect)
        if box and rect[4] == C.COUNTER_TOP_Z:
            t, axis = min((t, axis), _entry(c, u, box))
        lo, hi = EDGE_PAST  # past the edge, at right angles to it
        d = t + (lo + (hi - lo) * float(torch.rand(1, generator=gen))) / abs(u[axis])
        p = (c[0] + d * u[0], c[1] + d * u[1])
        if d <= EDGE_MAX and max(_outside(p, rect), -_outside(p, box) if box else -1.0) >= lo - 1e-6:
            return torch.tensor([d * u[0], d * u[1], 0.0], dtype=torch.float32)
        # else: too far, or a ray that only clipped the large box's corner and left it again
    return None


def negative_shift(gen) -> torch.Tensor:
    """A negative's shift (3,): a uniformly random direction, a length uniform in NEG_SHIFT (2-15 cm)."""
    u = torch.randn(3, generator=gen)
    lo, hi = C.NEG_SHIFT
    return u / u.norm() * (lo + (hi - lo) * torch.rand(1, generator=gen))


def discriminator_batch(scenes, index, gen, negative, edge=None, hide=False, shift_of=negative_shift):
    """index: list of (scene, object id); negative: (B,) bool, shift those by 2-15 cm in a random
    direction; edge: (B,) bool (ours), shift those negatives past their support's edge instead
    (`edge_shift`; a random shift where it finds none). hide (ours): each region leaves out the
    scene points the (shifted or real) object would hide from the camera, as the planner's
    DiscriminatorScore does (occlusion.hidden_by). shift_of(gen): a negative's shift (an exercise's own)."""
    q, reg = [], []
    for b, ((s, k), neg) in enumerate(zip(index, negative)):
        sc = scenes[s]
        x = resample(sc.objects[k], C.OBJ_POINTS, gen)
        shift = torch.zeros(3)
        if neg:
            shift = shift_of(gen)
            if edge is not None and edge[b]:
                e = edge_shift(sc, k, gen)
                shift = shift if e is None else e
        x = x + shift
        c = x.mean(0)
        rest = sc.points[sc.labels != k]
        hidden = hidden_by(sc.camera, x[None], rest) if hide and sc.camera is not None else None
        q.append(x - c)
        reg.append(contact_region(rest, c[None], C.SCENE_POINTS_MODEL, gen, hidden)[0])
    return torch.stack(q), torch.stack(reg)


def load_scenes(folder):
    """Every scene of a dataset folder as a Scene."""
    return [to_scene(r) for r in dataset.load(folder)]


def pair_index(scenes):
    return [
        (s, r)
        for s, sc in enumerate(scenes)
        for r, (i, j) in enumerate(sc.pairs)
        if i in sc.objects and j in sc.objects
    ]


def pair_distance(scenes, index):
    """Centroid distance (m) of each indexed pair's two object clouds."""
    return np.array(
        [
            float((scenes[s].objects[i].mean(0) - scenes[s].objects[j].mean(0)).norm())
            for s, r in index
            for i, j in [scenes[s].pairs[r]]
        ]
    )


def object_index(scenes):
    return [(s, k) for s, sc in enumerate(scenes) for k in sc.objects]
