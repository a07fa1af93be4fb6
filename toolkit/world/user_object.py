"""A user's own object: a mesh file that takes the place of a task's query.

    spec = load_user_object("my_cup.obj", scale=1.0)   # checked, recentred, cut into convex parts
    task = with_query(task, spec)                      # where the query stood, same anchor and goal

The file is an .obj, .stl or .ply in metres (`scale` for others: 0.001 for millimetres).  It is
checked before any work, each fault one line: not there, not a mesh, empty, inside-out, in the
wrong units (wider than a kitchen or smaller than a grape), or too wide for the Panda's fingers.
It is recentred to the centre of its base and cut into convex parts by CoACD (world/ycb.py's
settings).  It carries no colour or mass, so it gets USER_RGBA and USER_DENSITY; the robot names
it, as every object, by what its classifier and the image say.
"""

import os

import numpy as np
import trimesh

from . import scene as W
from . import ycb
from .objects import ObjectSpec, narrowest_width
from .sensing import Sensor
from .tasks import Task

SUFFIXES = (".obj", ".stl", ".ply")
USER_RGBA = (0.95, 0.5, 0.1, 1.0)  # our choice: an orange that no procedural family is drawn with on purpose
USER_DENSITY = 400.0  # our choice: kg/m^3 of its hull (a light, partly hollow kitchen object)
LARGEST = 0.6  # our choice: an object larger than this (m) is not a kitchen object in metres ...
SMALLEST = 0.01  # ... nor one smaller than this


class MeshError(ValueError):
    """A mesh file the toolkit cannot use as an object; the message says why and what to do."""


def read_mesh(path: str, scale: float = 1.0) -> trimesh.Trimesh:
    """The file's mesh, scaled, checked (see the module's docstring) and recentred to its base."""
    if not os.path.isfile(path):
        raise MeshError(f"--object {path}: no such file")
    if not path.lower().endswith(SUFFIXES):
        raise MeshError(f"--object {path}: give an {', '.join(SUFFIXES)} file")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh raises many kinds on a file that is not a mesh
        raise MeshError(f"--object {path}: not a mesh ({type(e).__name__}: {e})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"--object {path}: the file holds no triangles")
    mesh.apply_scale(scale)
    _check_size(path, mesh, scale)
    if mesh.is_watertight and mesh.volume < 0:
        raise MeshError(f"--object {path}: the mesh is inside-out (its faces point inward); flip its normals")
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return mesh


def _check_size(path, mesh, scale):
    size = float(mesh.extents.max())
    if size > LARGEST:
        raise MeshError(
            f"--object {path}: it is {size:.3g} m across at --scale {scale:g}; in millimetres? pass --scale 0.001"
        )
    if size < SMALLEST:
        raise MeshError(f"--object {path}: it is {size:.3g} m across at --scale {scale:g}; in metres? raise --scale")
    narrowest = narrowest_width(mesh.vertices)
    if narrowest >= ycb.HAND_FIT:
        raise MeshError(
            f"--object {path}: it is {100 * narrowest:.3g} cm wide at its narrowest; "
            f"the Panda's fingers take objects under {100 * ycb.HAND_FIT:.0f} cm"
        )


def load_user_object(path: str, scale: float = 1.0) -> ObjectSpec:
    """The file as an object (parts by CoACD; a convex mesh is its own one part)."""
    import coacd

    mesh = read_mesh(path, scale)
    if mesh.is_convex:
        parts = [mesh.convex_hull]
    else:
        coacd.set_log_level("error")
        found = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), **ycb.COACD)
        parts = [trimesh.convex.convex_hull(ycb.small_hull(v)) for v, _ in found]
    mass = USER_DENSITY * float(mesh.convex_hull.volume)
    return ObjectSpec(os.path.splitext(os.path.basename(path))[0], "user", parts, USER_RGBA, mass)


def with_query(task, spec: ObjectSpec):
    """The task with its query replaced by `spec`, dropped where the query was dropped, the scene
    settled and sensed again; the anchor and the goal stay."""
    old = task.world.spec
    objects = [spec if k == task.query - 1 else o for k, o in enumerate(old.objects)]
    world = W.build_world(W.SceneSpec(objects, old.poses, old.drawer_open, old.big_box, old.seed, old.robot_q))
    if not W.settle(world):
        raise RuntimeError(f"--object {spec.name}: the scene did not settle with it in the query's place")
    with Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng([task.seed, 1]))
    if (obs.labels == task.query).sum() == 0:
        raise RuntimeError(f"--object {spec.name}: the camera does not see it where the query stood")
    return Task(world, obs, task.query, task.anchor, task.goal, task.seed)
