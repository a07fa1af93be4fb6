"""Lesson 02: from RGB-D to a segmented point cloud.

The robot never reads the simulator's state: it sees what a camera sees.  MuJoCo's renderer
gives an RGB image, metric depth and a segmentation image (which object each pixel shows).
Back-projecting every valid pixel through the pinhole intrinsics and the camera's pose gives a
world-frame point cloud with a segment id per point, the input of every model:

    z = depth(u, v),  p_cam = (z (u + 1/2 - c_x) / f, -z (v + 1/2 - c_y) / f, -z),  p = t + R p_cam

We compare it with the cloud rendered with one object removed, and with the sensor noise model
(depth noise growing with distance, pixels dropped at depth edges).
"""

# %% setup
import numpy as np

from toolkit.lesson import Lesson
from toolkit.viewer import save_png, segment_colors
from toolkit.viewer.drawing import above_floor
from toolkit.world import scene as W
from toolkit.world import sensing


def extra(ap):
    ap.add_argument("--hide", type=int, default=1, help="the object rendered away in the third step")


TRY_THIS = (
    "--hide 2",
    "Another object removed: the points it hid appear where it stood, and its shadow on the counter fills in.",
)

with Lesson("02_rgbd_to_point_cloud", __doc__, extra=extra, try_this=TRY_THIS) as L:
    world = W.world_with_stack(L.args.seed)  # the first scene from --seed on with a stack
    sensor = sensing.Sensor(world)

    # %% the three images
    # One render each (world/sensing.py, `Sensor.observe`): RGB, depth in metres along the view
    # axis, and the segmentation (each pixel's geom, mapped to its object's segment id).
    obs = sensor.observe(rgb=True)
    save_png(L.path("rgb.png"), obs.rgb)
    save_png(L.path("depth.png"), obs.depth)
    seg_rgb = segment_colors(obs.seg)  # the kitchen grey, each object in its mesh's colour (as in the 3D view)
    for k, obj in enumerate(world.spec.objects, start=1):
        seg_rgb[obs.seg == k] = obj.rgba[:3]
    save_png(L.path("segmentation.png"), (255 * seg_rgb).astype(np.uint8))
    L.thumbnail((255 * seg_rgb).astype(np.uint8))  # the start page shows the segmentation
    L.viewer.step("the camera's view: RGB, depth and segmentation")
    L.viewer.world(world, keep=False)  # the meshes in this step only: the clouds below are what the robot has
    for name in ("rgb", "depth", "segmentation"):
        L.image(f"{name} ({obs.rgb.shape[1]} x {obs.rgb.shape[0]} pixels)", L.path(f"{name}.png"))
    L.say(f"images saved in {L.args.out}: rgb.png, depth.png, segmentation.png")

    # %% the cloud: every valid pixel back-projected, robot pixels dropped
    # Each object's points carry its segment id and are drawn in its mesh's colour; the kitchen's
    # are grey. The far sides of objects are missing: one camera sees one side.
    work = above_floor(obs.points)  # leave the floor out of the picture
    L.viewer.step("segmented point cloud (noise off)")
    L.viewer.cloud("cloud/clean", obs.points[work], obs.labels[work])
    counts = np.bincount(obs.labels[obs.labels > 0], minlength=world.n_objects + 1)[1:]
    L.say("points per object: " + ", ".join(f"{k + 1}:{c}" for k, c in enumerate(counts)))

    # %% one object removed, as the paper renders for every object
    # What was behind it is now seen: the counter, the drawer, the objects it hid.
    hidden = sensor.observe(hide=(L.args.hide,))
    w2 = above_floor(hidden.points)
    L.viewer.step(f"the same view with object {L.args.hide} removed")
    L.viewer.cloud(f"cloud/without_{L.args.hide}", hidden.points[w2], hidden.labels[w2])

    # %% sensor noise on
    # A Kinect-like model: Gaussian depth noise sigma(z) = 1 mm + 2.5 mm z^2, and pixels dropped
    # where the depth jumps by more than 2 cm within 3 x 3 pixels (edges), and 1% at random.
    noisy = sensor.observe(noise=True, rng=np.random.default_rng(L.args.seed))
    w3 = above_floor(noisy.points)
    L.viewer.step("sensor noise on")
    L.viewer.cloud("cloud/noisy", noisy.points[w3], noisy.labels[w3])
    sensor.close()
    L.figure("points (clean)", len(obs.points))
    L.figure("points dropped by the sensor model (%)", 100 * (1 - len(noisy.points) / len(obs.points)))
