"""Lesson 01: the kitchen world.

A random kitchen scene (Panda, counter, cabinet with its top drawer, 3-7 objects)
is composed with dm_control.mjcf, dropped, and settled by MuJoCo physics.
"""

# %% setup
import numpy as np

from toolkit.viewer import Lesson
from toolkit.world import scene as W

with Lesson("01_kitchen_world", __doc__) as L:
    # %% build a random scene: the same seed always gives the same scene.
    # random_world samples objects and drop poses (counter, open drawer, stacks), runs physics
    # until everything is at rest, and resamples a scene that tips over or falls.
    world = W.random_world(L.args.seed, drawer_open=True)
    spec = world.spec
    L.say(f"{world.n_objects} objects: {', '.join(o.family for o in spec.objects)}; drawer open: {spec.drawer_open}")
    L.viewer.step("objects at their drop poses")
    L.viewer.world(W.build_world(spec), "dropped", keep=False)

    # %% after settling
    moved = [np.linalg.norm(world.object_pose(k)[0][:2] - spec.poses[k - 1, :2]) for k in range(1, world.n_objects + 1)]
    L.say(f"settled after {world.data.time:.2f} s of simulated time")
    L.viewer.step("after settling")
    L.viewer.world(world, "settled", keep=False)

    # %% the settled scene stays put: 500 more steps
    before = np.array([world.object_pose(k)[0] for k in range(1, world.n_objects + 1)])
    W.step(world, 500)
    after = np.array([world.object_pose(k)[0] for k in range(1, world.n_objects + 1)])
    drift = float(np.linalg.norm(after - before, axis=1).max())
    L.viewer.step("500 steps later")
    L.viewer.world(world, "later", keep=False)
    L.figure("largest drift over 500 steps (mm)", 1000 * drift)
    L.figure("largest horizontal move while settling (mm)", 1000 * float(max(moved)))
