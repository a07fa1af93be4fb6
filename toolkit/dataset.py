"""The dataset generator: random settled scenes -> segmented clouds + predicate labels, in shards.

Shard n holds scenes n*S .. n*S+S-1; scene s is built from seed (seed, s), so
the same seed gives the same data, whatever the number of workers.  Each shard
is written to a temporary file and renamed, so a crash loses at most the
shards in progress and a rerun resumes.
"""
import json
import multiprocessing as mp
import os
import sys

import numpy as np

from . import __version__
from . import config as C


def scene_record(world, obs, rng):
    """One scene as a dict of arrays."""
    from . import predicates as P
    n = len(obs.points)
    keep = np.sort(rng.choice(n, min(n, C.SCENE_POINTS), replace=False))
    obj_pts, obj_lab = [], []
    for k in range(1, world.n_objects + 1):
        x = obs.object_cloud(k)
        if len(x) > C.OBJ_CLOUD_MAX:
            x = x[np.sort(rng.choice(len(x), C.OBJ_CLOUD_MAX, replace=False))]
        obj_pts.append(x)
        obj_lab.append(np.full(len(x), k, np.int16))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    # exact geometry, to label the query moved elsewhere (examples.moved_batch): convex hull vertices
    hulls = [world.object_hull(k) for k in range(1, world.n_objects + 1)]
    poses = np.array([np.r_[world.data.xpos[b], world.data.xquat[b]] for b in world.body_ids], np.float32)
    return {
        "points": obs.points[keep], "labels": obs.labels[keep].astype(np.int16),
        "parts": obs.parts[keep].astype(np.int16),
        "obj_points": np.concatenate(obj_pts).astype(np.float32), "obj_labels": np.concatenate(obj_lab),
        "cam_K": obs.camera.K, "cam_pos": obs.camera.pos, "cam_R": obs.camera.R,
        "poses": poses, "families": np.array([o.family for o in world.spec.objects]),
        "hull_points": np.concatenate(hulls).astype(np.float32),
        "hull_labels": np.concatenate([np.full(len(h), k + 1, np.int16) for k, h in enumerate(hulls)]),
        "pairs": np.array(pairs, np.int16).reshape(-1, 2),
        "predicates": P.ground_truth(world, pairs).reshape(-1, len(P.PREDICATES)),
        "drawer_open": np.array(world.spec.drawer_open), "big_box": np.array(world.spec.big_box),
    }


def make_scene(seed, index, noise=True, families=None):
    """Build, settle, sense and label scene `index` of dataset `seed`."""
    from . import sensing, world as W
    scene_seed = int(np.random.default_rng([seed, index]).integers(2 ** 31))
    kw = {"families": tuple(families)} if families else {}
    world = W.random_world(scene_seed, **kw)
    with sensing.Sensor(world) as sensor:
        obs = sensor.observe(noise=noise, rng=np.random.default_rng([scene_seed, 1]))
    rec = scene_record(world, obs, np.random.default_rng([scene_seed, 2]))
    rec["scene_seed"] = np.array(scene_seed)
    return rec


def _shard_path(out, n):
    return os.path.join(out, f"shard_{n:05d}.npz")


def write_shard(args):
    """Worker: generate one shard and rename it into place. Returns its scene count."""
    out, seed, n, first, count, noise, families = args
    recs = {}
    for s in range(first, first + count):
        for key, val in make_scene(seed, s, noise, families).items():
            recs[f"{s:07d}/{key}"] = val
    tmp = os.path.join(out, f".tmp_shard_{n:05d}_{os.getpid()}.npz")
    np.savez(tmp, **recs)
    os.replace(tmp, _shard_path(out, n))
    return count


def generate(out, scenes, seed=0, workers=1, noise=True, families=None, progress=True):
    """Write `scenes` scenes into `out` as shards; resumes an interrupted run."""
    from tqdm import tqdm
    from . import objects
    if scenes <= 0:
        raise ValueError("--scenes must be a positive number of scenes")
    if workers <= 0:
        raise ValueError("--workers must be at least 1")
    for f in families or ():
        if f not in objects.FAMILIES:
            raise ValueError(f"unknown object family {f!r}; training families are {', '.join(objects.FAMILIES)}"
                             + (" (held-out objects never appear in training data)" if f in objects.HELD_OUT else ""))
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, ".write_test")
        open(probe, "w").close()
        os.remove(probe)
    except OSError as e:
        raise ValueError(f"cannot write to {out!r}: {e.strerror}") from None
    meta = {"seed": seed, "scenes": scenes, "shard_scenes": C.SHARD_SCENES, "noise": noise,
            "families": list(families) if families else None, "version": __version__}
    meta_path = os.path.join(out, "meta.json")
    if os.path.exists(meta_path):
        old = json.load(open(meta_path))
        if {k: old.get(k) for k in ("seed", "shard_scenes", "noise", "families")} != \
                {k: meta[k] for k in ("seed", "shard_scenes", "noise", "families")}:
            raise ValueError(f"{out!r} holds a dataset made with other settings ({old}); use a new folder")
    json.dump(meta, open(meta_path, "w"), indent=1)
    jobs = []
    for n, first in enumerate(range(0, scenes, C.SHARD_SCENES)):
        count = min(C.SHARD_SCENES, scenes - first)
        if not os.path.exists(_shard_path(out, n)):
            jobs.append((out, seed, n, first, count, noise, tuple(families) if families else None))
    done = scenes - sum(j[4] for j in jobs)
    bar = tqdm(total=scenes, initial=done, desc="scenes", unit="scene", disable=not progress, file=sys.stderr)
    if workers == 1:
        for j in jobs:
            bar.update(write_shard(j))
    else:
        with mp.get_context("spawn").Pool(workers) as pool:
            for c in pool.imap_unordered(write_shard, jobs):
                bar.update(c)
    bar.close()
    return out


def load(folder, limit=None):
    """All scenes of a dataset folder as a list of dicts (sorted by scene index)."""
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"no dataset folder {folder!r}; make one with `python -m toolkit generate`")
    scenes = {}
    for name in sorted(os.listdir(folder)):
        if not (name.startswith("shard_") and name.endswith(".npz")):
            continue
        with np.load(os.path.join(folder, name)) as z:
            for key in z.files:
                s, field = key.split("/", 1)
                scenes.setdefault(int(s), {})[field] = z[key]
        if limit and len(scenes) >= limit:
            break
    out = [scenes[s] for s in sorted(scenes)]
    return out[:limit] if limit else out


def inspect(folder):
    """Scene and pair counts and the prevalence of every predicate (Table 2's bottom rows)."""
    from .predicates import PREDICATES
    scenes = load(folder)
    if not scenes:
        raise ValueError(f"{folder!r} holds no shards")
    labels = np.concatenate([s["predicates"] for s in scenes]).astype(bool)
    return {"scenes": len(scenes), "pairs": int(len(labels)),
            "prevalence": {p: float(labels[:, i].mean()) if len(labels) else 0.0 for i, p in enumerate(PREDICATES)},
            "objects_per_scene": float(np.mean([len(s["families"]) for s in scenes])),
            "drawer_open": float(np.mean([bool(s["drawer_open"]) for s in scenes]))}
