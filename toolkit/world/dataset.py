"""The dataset generator: random settled scenes -> segmented clouds + predicate labels, in shards.

Shard n holds scenes n*S .. n*S+S-1; scene s is built from seed (seed, s), so
the same seed gives the same data, whatever the number of workers or where they
run (local processes or a Dask cluster: toolkit.fanout).  Each shard comes back
to this process, is written to a temporary file and renamed, so a crash loses
at most the shards in progress and a rerun resumes.
"""

import glob
import json
import os
import sys
import zipfile

import numpy as np

from .. import __version__
from .. import config as C
from ..sizes import FULL

SCENE_POINTS = 6000  # our choice: points kept of each scene cloud
OBJ_CLOUD_MAX = 512  # our choice: points kept of each object's own cloud
SHARD_SCENES = FULL.shard_scenes


def scene_record(world, obs, rng):
    """One scene as a dict of arrays."""
    from . import predicates as P

    n = len(obs.points)
    keep = np.sort(rng.choice(n, min(n, SCENE_POINTS), replace=False))
    obj_pts, obj_lab = [], []
    for k in range(1, world.n_objects + 1):
        x = obs.object_cloud(k)
        if len(x) > OBJ_CLOUD_MAX:
            x = x[np.sort(rng.choice(len(x), OBJ_CLOUD_MAX, replace=False))]
        obj_pts.append(x)
        obj_lab.append(np.full(len(x), k, np.int16))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    # exact geometry, to label the query moved elsewhere (models.batches.moved_batch): convex hull vertices
    hulls = [world.object_hull(k) for k in range(1, world.n_objects + 1)]
    poses = np.array([np.r_[world.data.xpos[b], world.data.xquat[b]] for b in world.body_ids], np.float32)
    return {
        "points": obs.points[keep],
        "labels": obs.labels[keep].astype(np.int16),
        "parts": obs.parts[keep].astype(np.int16),
        "obj_points": np.concatenate(obj_pts).astype(np.float32),
        "obj_labels": np.concatenate(obj_lab),
        "cam_K": obs.camera.K,
        "cam_pos": obs.camera.pos,
        "cam_R": obs.camera.R,
        "poses": poses,
        "families": np.array([o.family for o in world.spec.objects]),
        "hull_points": np.concatenate(hulls).astype(np.float32),
        "hull_labels": np.concatenate([np.full(len(h), k + 1, np.int16) for k, h in enumerate(hulls)]),
        "pairs": np.array(pairs, np.int16).reshape(-1, 2),
        "predicates": P.ground_truth(world, pairs).reshape(-1, len(P.PREDICATES)),
        "drawer_open": np.array(world.spec.drawer_open),
        "big_box": np.array(world.spec.big_box),
    }


def make_scene(seed, index, noise=True, families=None, layout=C.LAYOUT, object_set=C.OBJECT_SET):
    """Build, settle, sense and label scene `index` of dataset `seed`: of the training families
    (object_set "procedural"), or of objects drawn from the YCB set ("ycb": test scenes only)."""
    from . import scene as W
    from . import seeds, sensing

    scene_seed = seeds.dataset_world(seed, index)
    kw = {"families": tuple(families)} if families else {}
    if object_set != "procedural":
        kw = {"object_set": object_set}
    world = W.random_world(scene_seed, layout=layout, **kw)
    with sensing.Sensor(world) as sensor:
        obs = sensor.observe(noise=noise, rng=seeds.rng("view noise", scene_seed))
    rec = scene_record(world, obs, seeds.rng("scene record", scene_seed))
    rec["scene_seed"] = np.array(scene_seed)
    return rec


def _shard_path(out, n):
    return os.path.join(out, f"shard_{n:05d}.npz")


def make_shard(job: dict) -> dict:
    """A job (toolkit.fanout): the scenes of one shard, as the arrays the shard file holds.  `job`
    carries every setting."""
    recs = {}
    for s in range(job["first"], job["first"] + job["count"]):
        scene = make_scene(job["seed"], s, job["noise"], job["families"], job["layout"], job["object_set"])
        for key, val in scene.items():
            recs[f"{s:07d}/{key}"] = val
    return recs


def write_shard(out: str, n: int, recs: dict) -> None:
    """Shard n's arrays into <out>/shard_<n>.npz: written to a temporary file, then renamed."""
    tmp = os.path.join(out, f".tmp_shard_{n:05d}_{os.getpid()}.npz")
    np.savez(tmp, **recs)
    os.replace(tmp, _shard_path(out, n))


def shard_ok(path, first, count):
    """Whether the shard file at `path` holds scenes first .. first + count - 1, every array of
    which reads back whole (each zip member's CRC-32 is checked as it is read)."""
    try:
        with np.load(path) as z:
            have = {int(k.split("/", 1)[0]) for k in z.files}
            for k in z.files:
                z[k]
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError):
        return False
    return have == set(range(first, first + count))


META_KEYS = ("seed", "scenes", "shard_scenes", "noise", "families")  # what every meta.json holds


def read_meta(folder: str) -> dict:
    """The dataset's meta.json as a dict, with a clear error when it is missing or unreadable."""
    path = os.path.join(folder, "meta.json")
    try:
        with open(path) as fh:
            meta = json.load(fh)
    except FileNotFoundError:
        raise ValueError(
            f"{path!r} is missing: {folder!r} is not a dataset made by `python -m toolkit generate`"
        ) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path!r} is not valid JSON ({e}); generate the dataset again with --fresh") from None
    missing = [k for k in META_KEYS if not isinstance(meta, dict) or k not in meta]
    if missing:
        raise ValueError(f"{path!r} is damaged: it lacks {', '.join(missing)}; generate the dataset again with --fresh")
    return meta


def _check_folder(out):
    """`out` can be written, and is new, empty or a dataset already (a run to resume)."""
    if os.path.isdir(out) and os.listdir(out) and not os.path.exists(os.path.join(out, "meta.json")):
        raise ValueError(f"{out!r} holds other files and no meta.json: it is not a dataset; name a new folder")
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, ".write_test")
        open(probe, "w").close()
        os.remove(probe)
    except OSError as e:
        raise ValueError(f"cannot write to {out!r}: {e.strerror}") from None


def _check_args(scenes, workers, families, layout, object_set):
    from . import objects

    C.check_layout(layout)
    C.check_object_set(object_set)
    if families and object_set != "procedural":
        raise ValueError("--families picks training families: it goes with the procedural object set only")
    if scenes <= 0:
        raise ValueError("--scenes must be a positive number of scenes")
    if workers <= 0:
        raise ValueError("--workers must be at least 1")
    for f in families or ():
        if f not in objects.FAMILIES:
            raise ValueError(
                f"unknown object family {f!r}; training families are {', '.join(objects.FAMILIES)}"
                + (" (held-out objects never appear in training data)" if f in objects.HELD_OUT else "")
            )


def _jobs(out, scenes, shard_scenes, settings):
    """The shards still to write, {name: job}: missing ones, and any that do not open or hold the
    wrong scenes.  Shard boundaries depend on shard_scenes alone, never on the workers."""
    jobs = {}
    for n, first in enumerate(range(0, scenes, shard_scenes)):
        count = min(shard_scenes, scenes - first)
        path = _shard_path(out, n)
        if os.path.exists(path) and not shard_ok(path, first, count):
            print(f"{path}: damaged, written again", file=sys.stderr)
            os.remove(path)
        if not os.path.exists(path):
            jobs[f"shard {n} (scenes {first}-{first + count - 1})"] = {
                **settings,
                "n": n,
                "first": first,
                "count": count,
            }
    return jobs


def _write_meta(out: str, meta: dict) -> None:
    """meta.json, after checking that a dataset already there was made with the same settings (its
    size too: a run resumes only the dataset it began); the difference named where it was not."""
    if os.path.exists(os.path.join(out, "meta.json")):
        old = read_meta(out)
        keys = ("seed", "scenes", "shard_scenes", "noise", "families", "layout", "objects")
        was = {"layout": "sparse", "objects": "procedural"}  # what a folder written without the key holds
        differ = [f"{k} {old.get(k, was.get(k))} (asked: {meta[k]})" for k in keys if old.get(k, was.get(k)) != meta[k]]
        if differ:
            raise ValueError(
                f"{out!r} holds a dataset made with other settings: {', '.join(differ)}; give them to resume it,"
                " or --fresh to start it again"
            )
    tmp = os.path.join(out, ".meta.json.part")
    with open(tmp, "w") as fh:
        json.dump(meta, fh, indent=1)
    os.replace(tmp, os.path.join(out, "meta.json"))


def start_afresh(out: str) -> None:
    """Remove a dataset's files from `out` (its meta.json and shards; nothing else), for --fresh."""
    if not os.path.isdir(out):
        return
    if os.listdir(out) and not os.path.exists(os.path.join(out, "meta.json")):
        raise ValueError(f"{out!r} holds other files and no meta.json: it is not a dataset; --fresh removes only one")
    for name in os.listdir(out):
        if name == "meta.json" or (name.startswith(("shard_", ".tmp_shard_")) and name.endswith(".npz")):
            os.remove(os.path.join(out, name))


def generate(
    out: str,
    scenes: int,
    seed: int = 0,
    workers: int = 1,
    noise: bool = True,
    families=None,
    progress: bool = True,
    shard_scenes: int = SHARD_SCENES,
    layout: str = C.LAYOUT,
    object_set: str = C.OBJECT_SET,
    cluster: str | None = None,
) -> str:
    """Write `scenes` scenes into `out` as shards of `shard_scenes`, made by `workers` local
    processes or on the Dask cluster at `cluster` (toolkit.fanout), each written here as it comes;
    resumes an interrupted run, checking the shards already there."""
    from tqdm import tqdm

    from ..fanout import Fanout, run_jobs

    _check_args(scenes, workers, families, layout, object_set)
    _check_folder(out)
    meta = {
        "seed": seed,
        "scenes": scenes,
        "shard_scenes": shard_scenes,
        "noise": noise,
        "families": list(families) if families else None,
        "layout": layout,
        "objects": object_set,
        "version": __version__,
    }
    _write_meta(out, meta)
    for stale in glob.glob(os.path.join(out, ".tmp_shard_*.npz")):  # left by a run that was stopped
        os.remove(stale)
    settings = {"seed": seed, "noise": noise, "families": meta["families"], "layout": layout, "object_set": object_set}
    jobs = _jobs(out, scenes, shard_scenes, settings)
    done = scenes - sum(j["count"] for j in jobs.values())
    bar = tqdm(total=scenes, initial=done, desc="scenes", unit="scene", disable=not progress, file=sys.stderr)

    def arrived(name, recs):
        write_shard(out, jobs[name]["n"], recs)
        bar.update(jobs[name]["count"])

    failed = run_jobs(make_shard, jobs, Fanout(workers, cluster), arrived)
    bar.close()
    if failed:
        raise RuntimeError(f"{len(failed)} shards failed ({', '.join(failed)}); run the same command again to retry")
    return out


def load(folder: str, limit: int | None = None) -> list:
    """All scenes of a dataset folder as a list of dicts (sorted by scene index)."""
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"no dataset folder {folder!r}; make one with `python -m toolkit generate`")
    scenes = {}
    for name in sorted(os.listdir(folder)):
        if not (name.startswith("shard_") and name.endswith(".npz")):
            continue
        path = os.path.join(folder, name)
        try:
            with np.load(path) as z:
                for key in z.files:
                    s, field = key.split("/", 1)
                    scenes.setdefault(int(s), {})[field] = z[key]
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
            raise ValueError(
                f"shard {path!r} is damaged ({type(e).__name__}); run the same `generate` command"
                " again to write it anew"
            ) from None
        if limit and len(scenes) >= limit:
            break
    out = [scenes[s] for s in sorted(scenes)]
    return out[:limit] if limit else out


def inspect(folder: str) -> dict:
    """Scene and pair counts and the prevalence of every predicate (Table 2's bottom rows)."""
    scenes = load(folder)
    meta = read_meta(folder)
    if not scenes:
        raise ValueError(f"{folder!r} holds no shards")
    labels = np.concatenate([s["predicates"] for s in scenes]).astype(bool)
    return {
        "scenes": len(scenes),
        "scenes_asked": meta["scenes"],
        "complete": len(scenes) == meta["scenes"],
        "pairs": int(len(labels)),
        "prevalence": {p: float(labels[:, i].mean()) if len(labels) else 0.0 for i, p in enumerate(C.PREDICATES)},
        "objects_per_scene": float(np.mean([len(s["families"]) for s in scenes])),
        "drawer_open": float(np.mean([bool(s["drawer_open"]) for s in scenes])),
    }
