"""Lesson 01: the kitchen world.

Everything the robot will see and do happens in a MuJoCo simulation.  A kitchen scene is
composed with dm_control.mjcf: the Franka Panda (from the same URDF placo will use for IK), a
counter, a cabinet with its top drawer, sometimes a large box, and 3-7 objects: real YCB scans
(cans, boxes, bottles, a mug, a bowl, fruit), each cut into convex parts for MuJoCo's contacts, or
with `--objects procedural` the shapes the models train on, made with trimesh (mugs, bowls,
bottles, boxes, cylinders, cans).  The objects are dropped in the paper's
clutter, beside each other, touching and in stacks, on the counter and in the open drawer, and
physics settles them.  A scene that
tips over or slides away is drawn again, so every scene is at rest: the configurations the
planner must learn to produce.
"""

# %% setup
import numpy as np

from toolkit.lesson import Lesson
from toolkit.viewer import framing
from toolkit.world import scene as W


def extra(ap):
    ap.add_argument("--count", type=int, default=None, help="how many objects (default: 3-7 at random)")


TRY_THIS = (
    "--count 7",
    "A full counter: more objects land on others' flat tops (stacks) or against each other, the settling "
    "takes longer, and more draws are thrown away before one settles.",
)

with Lesson("01_kitchen_world", __doc__, extra=extra, try_this=TRY_THIS) as L:
    # %% build a random scene: the same seed always gives the same scene
    # `random_world` (world/scene.py) draws a SceneSpec (objects and drop poses) from the seed,
    # compiles it into a MuJoCo model, runs physics until every object moves slower than 5 mm/s,
    # and draws again when an object tipped over, slid more than 6 cm or fell.  The drop poses
    # are the paper's clutter (world/layouts.py): objects slid beside others until they touch or
    # nearly do, and stacked on flat tops; `world_with_stack` takes the first scene from --seed
    # on that holds a stack.
    scans = None if L.args.objects == "procedural" else L.args.objects  # procedural: the training families
    world = W.world_with_stack(L.args.seed, drawer_open=True, n_objects=L.args.count, object_set=scans)
    spec = world.spec
    L.viewer.step("objects at their drop poses, 2 mm above their supports")
    L.say(f"{world.n_objects} objects: {', '.join(o.name for o in spec.objects)}; drawer open: {spec.drawer_open}")
    L.viewer.world(W.build_world(spec), "dropped", keep=False)

    # %% after settling
    # MuJoCo steps the scene at 2 ms; the objects fall the last 2 mm, settle into contact, and
    # those on a stack come to rest on the object below.
    moved = [np.linalg.norm(world.object_pose(k)[0][:2] - spec.poses[k - 1, :2]) for k in range(1, world.n_objects + 1)]
    L.viewer.step("after settling", framing(np.array([world.object_pose(k)[0] for k in range(1, world.n_objects + 1)])))
    L.say(f"settled after {world.data.time:.2g} s of simulated time")
    L.viewer.world(world, "settled", keep=False)

    # %% the settled scene stays put: 500 more steps
    # This is what "stable" means in the paper's evaluation: 500 more physics steps, and an object
    # that moves less than 5 cm is stable.
    before = np.array([world.object_pose(k)[0] for k in range(1, world.n_objects + 1)])
    W.step(world, 500)
    after = np.array([world.object_pose(k)[0] for k in range(1, world.n_objects + 1)])
    drift = float(np.linalg.norm(after - before, axis=1).max())
    L.viewer.step("500 steps later")
    L.say(f"the largest drift over those 500 steps: {1000 * drift:.2g} mm")
    L.viewer.world(world, "later", keep=False)
    L.figure("largest drift over 500 steps (mm)", 1000 * drift)
    L.figure("largest horizontal move while settling (mm)", 1000 * float(max(moved)))
