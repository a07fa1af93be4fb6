"""What a process running the classroom's jobs keeps between them: the models (loaded once), built
kitchens and IK solvers, each lent to one job at a time.

    with lent(scene, physics) as (task, ik):   # scene: a Scene; physics: a state vector, or None
        ...                                    # the world at that state; the arm's solver

A scene is made from its recipe (`Scene`: the seed, the setting, the object set and the
instructor's object), so any process can make it again: the server's (one machine) or a Dask
worker's (`classroom --cluster`).  A job brings the state the student's scene is in (`physics`,
MuJoCo's integration state: every position, velocity, control and warm start), so a kitchen made
here and one made elsewhere step alike.  Kitchens are kept by recipe, at most KEEP_WORLDS, the
least recently used dropped first; two jobs on one recipe get two kitchens.
"""

import contextlib
import threading
from dataclasses import dataclass

import mujoco
import numpy as np

from ..models import load_models
from ..models.classifier import load_classifier

SETTINGS = {"counter": {"drawer_open": False}, "drawer": {"drawer_open": True}, "large box": {"big_box": True}}
KEEP_WORLDS = 12  # our choice: kitchens a process keeps for later jobs (each holds a MuJoCo scene)
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class Scene:
    """A classroom scene's recipe: scene `seed` (tasks.make_task, reachable goals) in a setting."""

    seed: int
    setting: str = "counter"  # a key of SETTINGS
    objects: str = "ycb"  # the object set
    user: object = None  # the instructor's own object (an ObjectSpec, `classroom --object`) as the query

    @property
    def key(self) -> tuple:
        return (self.seed, self.setting, self.objects, None if self.user is None else self.user.name)

    def words(self) -> str:
        return f"scene {self.seed} ({self.setting}, {self.objects} objects)"


_lock = threading.Lock()
_models, _free, _ik = {}, {}, []  # checkpoints -> Models; scene key -> [task, ...]; free IK solvers
_used = []  # scene keys, least recently used first


class Models:
    """The relation predictor, the discriminators (loaded when first asked for) and the classifier."""

    def __init__(self, checkpoints: str | None = None):
        self.checkpoints = checkpoints
        self.rel, disc = load_models(checkpoints)
        self.discs = {"discriminator.pt": disc}
        _, self.clf = load_classifier(checkpoints)
        self.lock = threading.Lock()

    def disc(self, name: str):
        with self.lock:
            if name not in self.discs:
                self.discs[name] = load_models(self.checkpoints, name)[1]
            return self.discs[name]


def models(checkpoints: str | None = None) -> Models:
    """The classroom's models from `checkpoints`, loaded once in this process."""
    with _lock:
        if checkpoints not in _models:
            _models[checkpoints] = Models(checkpoints)
        return _models[checkpoints]


def make(scene: Scene):
    """The scene's task, made from its recipe (the first view sensed, as make_task senses it)."""
    from ..world.tasks import make_task
    from ..world.user_object import with_query

    task = make_task(scene.seed, reachable=True, object_set=scene.objects, **SETTINGS[scene.setting])
    return task if scene.user is None else with_query(task, scene.user)


def physics_of(world) -> np.ndarray:
    """The world's integration state (mj_getState)."""
    out = np.empty(mujoco.mj_stateSize(world.model, STATE))
    mujoco.mj_getState(world.model, world.data, out, STATE)
    return out


def set_physics(world, physics) -> None:
    mujoco.mj_setState(world.model, world.data, np.asarray(physics, float), STATE)
    mujoco.mj_forward(world.model, world.data)


@contextlib.contextmanager
def lent(scene: Scene, physics=None):
    """(task, ik): a kitchen of `scene` at `physics` (its first state when None) and an IK solver,
    this job's alone until the block ends."""
    from ..robot import IK

    with _lock:
        task = (_free.get(scene.key) or [None]).pop()
        ik = _ik.pop() if _ik else None
    if task is None:
        task = make(scene)
        task.first_physics = physics_of(task.world)
    set_physics(task.world, task.first_physics if physics is None else physics)
    ik = ik or IK()
    try:
        yield task, ik
    finally:
        with _lock:
            _free.setdefault(scene.key, []).append(task)
            _ik.append(ik)
            if scene.key in _used:
                _used.remove(scene.key)
            _used.append(scene.key)
            _trim()


def _trim():
    """Drop the least recently used kitchens beyond KEEP_WORLDS (the caller holds the lock)."""
    while sum(len(v) for v in _free.values()) > KEEP_WORLDS and _used:
        key = _used[0]
        if _free.get(key):
            _free[key].pop(0)
        if not _free.get(key):
            _free.pop(key, None)
            _used.pop(0)
