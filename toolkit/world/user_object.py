"""A user's own object: a mesh file that takes the place of a task's query, as a shipped scan does.

    spec = load_user_object("padlock.stl", scale=1.0)   # checked, recentred, cut into convex parts
    task = with_query(task, spec)                      # where the query stood, same anchor and goal
    task = task_with(spec, lambda r: make_task(seed, redraw=r))   # ... in the first layout it is seen in
    objects = load_folder("my_meshes/")                # every mesh of a folder, and why the others are left out

The file is an .obj, .stl or .ply in metres (`scale` for others: 0.001 for millimetres).  It is
checked before any work, each fault one line: not there, not a mesh, empty, inside-out, in the
wrong units (wider than a kitchen or smaller than a grape).  Its origin may be anywhere (at its
base, its centre or far off): it is recentred to the centre of its base, as every object is.  It
gets what a YCB scan gets: convex parts by CoACD (world/ycb.py's settings), kept in the cache
folder by the file's hash, the scale and the settings, so that a mesh is decomposed once; a mass
from its volume and a density (the YCB objects' median by default); the scans' friction.  It
carries no colour, so it is drawn in USER_RGBA.  It is called by its file's name ("padlock.stl",
"038_padlock.stl": the padlock).  Whether the Panda's hand can take it is the robot's to say
(robot.grasp.offers_grasp), before any planning.
"""

import hashlib
import json
import os
import re

import numpy as np
import trimesh

from .. import config as C
from . import scene as W
from . import seeds, ycb
from .objects import ObjectSpec
from .sensing import Sensor
from .tasks import QUERY_DRAWS, Task

SUFFIXES = (".obj", ".stl", ".ply")
USER_RGBA = (0.95, 0.5, 0.1, 1.0)  # our choice: an orange that no procedural family is drawn with on purpose
USER_DENSITY = C.USER_DENSITY
VERTEX_DIGITS = 9  # a recentred mesh's coordinates rounded to a nanometre (a file's origin leaves no trace)
MASS_DIGITS = 6  # its mass to the milligram
MAX_FACES = 500_000  # our choice: a mesh of more triangles is refused (its page and its parts would take minutes)
LARGEST = 0.6  # our choice: an object larger than this (m) is not a kitchen object in metres ...
SMALLEST = 0.01  # ... nor one smaller than this


class MeshError(ValueError):
    """A mesh file the toolkit cannot use as an object; the message says why and what to do."""


def display_name(path: str) -> str:
    """The object's name from its file: "038_padlock.stl" and "padlock.obj" are the padlock; YCB's
    "065-b_cups.stl" is the cups b."""
    stem = os.path.splitext(os.path.basename(path))[0]
    m = re.match(r"^\d+(?:-([a-z]))?[_ -]+(.+)$", stem)  # YCB's "038_" and "065-b_" prefixes
    if m:
        stem = m.group(2) + (f" {m.group(1)}" if m.group(1) else "")
    return re.sub(r"[_\-\s]+", " ", stem).strip().lower() or "object"


def read_mesh(path: str, scale: float = 1.0) -> trimesh.Trimesh:
    """The file's mesh, scaled, checked (see the module's docstring) and recentred to its base."""
    if not os.path.isfile(path):
        raise MeshError(f"--object {path}: no such file")
    if not path.lower().endswith(SUFFIXES):
        raise MeshError(f"--object {path}: give an {', '.join(SUFFIXES)} file")
    if not (np.isfinite(scale) and scale > 0):
        raise MeshError(f"--object {path}: --scale must be a number above 0, not {scale}")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh raises many kinds on a file that is not a mesh
        raise MeshError(f"--object {path}: not a mesh ({type(e).__name__}: {str(e).splitlines()[0][:120]})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"--object {path}: the file holds no triangles")
    if len(mesh.faces) > MAX_FACES:
        raise MeshError(
            f"--object {path}: {len(mesh.faces):,} triangles; give a mesh of at most {MAX_FACES:,} (decimate it,"
            " e.g. with trimesh's simplify_quadric_decimation)"
        )
    mesh.apply_scale(scale)
    _check_size(path, mesh, scale)
    if mesh.is_watertight and mesh.volume < 0:
        raise MeshError(f"--object {path}: the mesh is inside-out (its faces point inward); flip its normals")
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    mesh.vertices = np.round(mesh.vertices, VERTEX_DIGITS)  # where its origin stood is forgotten to the last bit
    return mesh


def _check_size(path, mesh, scale):
    size = float(mesh.extents.max())
    if not np.isfinite(size) or size > LARGEST:
        raise MeshError(
            f"--object {path}: it is {size:.3g} m across at --scale {scale:g}; in millimetres? pass --scale 0.001"
        )
    if size < SMALLEST:
        raise MeshError(f"--object {path}: it is {size:.3g} m across at --scale {scale:g}; in metres? raise --scale")
    try:
        volume = float(mesh.convex_hull.volume)
    except Exception:  # Qhull's many-line complaint about a flat or degenerate mesh
        volume = 0.0
    if not volume > 0:
        raise MeshError(f"--object {path}: the mesh is flat or degenerate (it has no volume)")


def cache_dir() -> str:
    """Where made parts are kept: $TOOLKIT_CACHE, or ~/.cache/toolkit."""
    return os.environ.get("TOOLKIT_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "toolkit")


def parts_key(path: str, scale: float) -> str:
    """What a mesh's parts are made from: the file's bytes, the scale and CoACD's settings."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        h.update(fh.read())
    h.update(json.dumps({"scale": scale, **ycb.COACD}, sort_keys=True).encode())
    return h.hexdigest()[:20]


def convex_parts(mesh: trimesh.Trimesh, key: str) -> list:
    """The recentred mesh's convex parts: itself where convex, else CoACD's, kept in the cache by key."""
    if mesh.is_convex:
        return [mesh.convex_hull]
    path = os.path.join(cache_dir(), "user_parts", f"{key}.npz")
    if os.path.exists(path):
        with np.load(path) as f:
            return [trimesh.convex.convex_hull(f[k].astype(float)) for k in sorted(f.files, key=lambda k: int(k[4:]))]
    import coacd

    coacd.set_log_level("error")
    hulls = [ycb.small_hull(v) for v, _ in coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), **ycb.COACD)]
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".part.npz"
    np.savez_compressed(tmp, **{f"part{n}": v for n, v in enumerate(hulls)})
    os.replace(tmp, path)  # a stopped decomposition leaves nothing that reads as made
    return [trimesh.convex.convex_hull(v.astype(float)) for v in hulls]


def load_user_object(path: str, scale: float = 1.0, density: float = USER_DENSITY) -> ObjectSpec:
    """The file as an object (see the module's docstring)."""
    if not (np.isfinite(density) and density > 0):
        raise MeshError(f"--density must be a number of kg/m^3 above 0, not {density}")
    mesh = read_mesh(path, scale)
    parts = convex_parts(mesh, parts_key(path, scale))
    volume = float(mesh.volume if mesh.is_watertight else mesh.convex_hull.volume)
    return ObjectSpec(display_name(path), "user", parts, USER_RGBA, round(density * volume, MASS_DIGITS))


def load_folder(folder: str, scale: float = 1.0, density: float = USER_DENSITY) -> tuple:
    """(the objects of the folder's meshes, {file: why it cannot be used}), in the files' order."""
    if not os.path.isdir(folder):
        raise MeshError(f"--objects {folder}: no such folder (give procedural, ycb or a folder of meshes)")
    files = sorted(f for f in os.listdir(folder) if f.lower().endswith(SUFFIXES))
    if not files:
        raise MeshError(f"--objects {folder}: the folder holds no {', '.join(SUFFIXES)} file")
    objects, refused = [], {}
    for f in files:
        try:
            spec = load_user_object(os.path.join(folder, f), scale, density)
        except MeshError as e:
            refused[f] = str(e).split(": ", 1)[-1]
            continue
        if any(o.name == spec.name for o in objects):
            refused[f] = f"another file of the folder is the {spec.name} too: rename one"
            continue
        objects.append(spec)
    return tuple(objects), refused


class NotPlaced(RuntimeError):
    """The user's object, where the query stood, did not settle or is hidden from the camera."""


def with_query(task, spec: ObjectSpec):
    """The task with its query replaced by `spec`, dropped where the query was dropped, the scene
    settled and sensed again; the anchor and the goal stay."""
    old = task.world.spec
    objects = [spec if k == task.query - 1 else o for k, o in enumerate(old.objects)]
    world = W.build_world(W.SceneSpec(objects, old.poses, old.drawer_open, old.big_box, old.seed, old.robot_q))
    if not W.settle(world):
        raise NotPlaced(f"the scene did not settle with the {spec.name} in the query's place")
    with Sensor(world) as s:
        obs = s.observe(noise=True, rng=seeds.rng("view noise", task.seed))
    seen = int((obs.labels == task.query).sum())
    if seen < C.MIN_VISIBLE_POINTS:
        raise NotPlaced(
            f"the camera sees {seen} points of the {spec.name} where the query stood (it needs"
            f" {C.MIN_VISIBLE_POINTS}): it is hidden there"
        )
    return Task(world, obs, task.query, task.anchor, task.goal, task.seed)


def for_command(task, spec: ObjectSpec):
    """with_query for plan and demo (`--object`): its refusal says what to try."""
    try:
        return with_query(task, spec)
    except NotPlaced as e:
        raise NotPlaced(f"--object {spec.name}: {e}; try another --seed") from None


def task_with(spec: ObjectSpec, make, draws: int = QUERY_DRAWS):
    """with_query on the first of `draws` layouts of one task (`make(redraw)`, make_task's redraw)
    where the user's object settles and is seen, as a named shipped query redraws its layout
    (tasks.QUERY_DRAWS): an evaluation's trial of a user's object is a trial of what it does."""
    for r in range(draws):
        try:
            return with_query(make(r), spec)
        except NotPlaced as e:
            why = e
    raise NotPlaced(f"{why} (and in each of the task's {draws} layouts)")
