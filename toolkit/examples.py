"""Training and evaluation examples built from dataset scenes (world-frame clouds -> model frames)."""
from dataclasses import dataclass

import numpy as np
import torch

from . import config as C
from . import dataset
from .models import contact_region, local_region, resample
from .transform import rotz


@dataclass
class Scene:
    points: torch.Tensor     # (S, 3) scene cloud
    labels: torch.Tensor     # (S,)
    objects: dict            # id -> (M, 3) object cloud
    pairs: np.ndarray        # (P, 2)
    predicates: np.ndarray   # (P, 10) bool


def to_scene(rec):
    objs = {}
    for k in np.unique(rec["obj_labels"]):
        x = rec["obj_points"][rec["obj_labels"] == k]
        if len(x) >= C.MIN_VISIBLE_POINTS:
            objs[int(k)] = torch.from_numpy(np.ascontiguousarray(x, np.float32))
    keep = np.random.default_rng(0).permutation(len(rec["points"]))[:C.SCENE_KEEP]   # fewer points: faster regions
    return Scene(torch.from_numpy(rec["points"][keep]), torch.from_numpy(rec["labels"][keep].astype(np.int64)), objs,
                 rec["pairs"].astype(int), rec["predicates"].astype(bool))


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
