"""Training and evaluation examples built from dataset scenes (world-frame clouds -> model frames)."""
from dataclasses import dataclass

import numpy as np
import torch

from . import config as C
from . import dataset
from . import predicates as P
from .models import contact_region, local_region, resample
from .transform import rotz


@dataclass
class Scene:
    points: torch.Tensor     # (S, 3) scene cloud
    labels: torch.Tensor     # (S,)
    objects: dict            # id -> (M, 3) object cloud
    pairs: np.ndarray        # (P, 2)
    predicates: np.ndarray   # (P, 10) bool
    hulls: dict = None       # id -> (H, 3) convex hull vertices of the exact mesh (datasets from session 6 on)


def to_scene(rec):
    objs = {}
    for k in np.unique(rec["obj_labels"]):
        x = rec["obj_points"][rec["obj_labels"] == k]
        if len(x) >= C.MIN_VISIBLE_POINTS:
            objs[int(k)] = torch.from_numpy(np.ascontiguousarray(x, np.float32))
    keep = np.random.default_rng(0).permutation(len(rec["points"]))[:C.SCENE_KEEP]   # fewer points: faster regions
    hulls = None
    if "hull_points" in rec:
        hulls = {int(k): torch.from_numpy(np.ascontiguousarray(rec["hull_points"][rec["hull_labels"] == k], np.float32))
                 for k in np.unique(rec["hull_labels"])}
    return Scene(torch.from_numpy(rec["points"][keep]), torch.from_numpy(rec["labels"][keep].astype(np.int64)), objs,
                 rec["pairs"].astype(int), rec["predicates"].astype(bool), hulls)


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
MOVED_MASK[[P.INDEX["near"], P.INDEX["touching"]]] = 0     # these need surface distances, not boxes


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
        u = torch.rand(4, generator=gen)         # (u[3] is unused; drawn so the shipped model reproduces)
        ang, rad, yaw = u[0] * 2 * np.pi, u[1] * C.MOVED_RADIUS, (u[2] * 2 - 1) * np.pi
        level = (oi[2] - vi[:, 2].min()) - (oj[2] - vj[:, 2].min())      # the two bottoms at one height
        dz = level + C.MOVED_DZ * torch.randn(1, generator=gen)[0]
        R = rotz(yaw[None])[0]
        t = oj + torch.stack([rad * torch.cos(ang), rad * torch.sin(ang), dz])
        a, b = resample(ci, C.OBJ_POINTS, gen), resample(cj, C.OBJ_POINTS, gen)
        truth = moved_truth(vi, vj, oi, R, t)
        xi.append((a - oi) @ R.T + t - oj)
        xj.append(b - oj)
        rho.append(torch.from_numpy(truth.astype(np.float32)))
    st = torch.stack
    return st(xi), st(xj), st(rho), MOVED_MASK.expand(len(index), -1)


def discriminator_batch(scenes, index, gen, negative):
    """index: list of (scene, object id); negative: (B,) bool, shift those by 2-15 cm in a random direction."""
    q, reg = [], []
    for (s, k), neg in zip(index, negative):
        sc = scenes[s]
        x = resample(sc.objects[k], C.OBJ_POINTS, gen)
        shift = torch.zeros(3)
        if neg:
            u = torch.randn(3, generator=gen)
            lo, hi = C.NEG_SHIFT
            shift = u / u.norm() * (lo + (hi - lo) * torch.rand(1, generator=gen))
        x = x + shift
        c = x.mean(0)
        rest = sc.points[sc.labels != k]
        q.append(x - c)
        reg.append(contact_region(rest, c[None], C.SCENE_POINTS_MODEL, gen)[0])
    return torch.stack(q), torch.stack(reg)


def load_scenes(folder):
    """Every scene of a dataset folder as a Scene."""
    return [to_scene(r) for r in dataset.load(folder)]


def pair_index(scenes):
    return [(s, r) for s, sc in enumerate(scenes) for r, (i, j) in enumerate(sc.pairs)
            if i in sc.objects and j in sc.objects]


def pair_distance(scenes, index):
    """Centroid distance (m) of each indexed pair's two object clouds."""
    return np.array([float((scenes[s].objects[i].mean(0) - scenes[s].objects[j].mean(0)).norm())
                     for s, r in index for i, j in [scenes[s].pairs[r]]])


def object_index(scenes):
    return [(s, k) for s, sc in enumerate(scenes) for k in sc.objects]
