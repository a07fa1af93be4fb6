"""Lesson 02: from RGB-D to a segmented point cloud.

MuJoCo's renderer gives RGB, metric depth and a segmentation image; back-projection
through the camera intrinsics and pose gives a world-frame cloud with a segment id
per point.  We compare it with the cloud rendered with one object removed, and with
the sensor noise model (depth noise growing with distance, dropped edge pixels).
"""

# %% setup
import numpy as np

from toolkit.viewer import Lesson, save_png, segment_colors
from toolkit.viewer.drawing import above_floor
from toolkit.world import scene as W
from toolkit.world import sensing

with Lesson("02_rgbd_to_point_cloud", __doc__) as L:
    world = W.random_world(L.args.seed)
    sensor = sensing.Sensor(world)

    # %% the three images
    obs = sensor.observe(rgb=True)
    save_png(L.path("rgb.png"), obs.rgb)
    save_png(L.path("depth.png"), obs.depth)
    save_png(L.path("segmentation.png"), (255 * segment_colors(obs.seg)).astype(np.uint8))
    L.say(f"images saved in {L.args.out}: rgb.png, depth.png, segmentation.png")

    # %% the cloud: every valid pixel back-projected, robot pixels dropped
    work = above_floor(obs.points)  # leave the floor out of the picture
    L.viewer.step("segmented point cloud (noise off)")
    L.viewer.cloud("cloud/clean", obs.points[work], obs.labels[work])
    counts = np.bincount(obs.labels[obs.labels > 0], minlength=world.n_objects + 1)[1:]
    L.say("points per object: " + ", ".join(f"{k + 1}:{c}" for k, c in enumerate(counts)))

    # %% one object removed, as the paper renders for every object
    hidden = sensor.observe(hide=(1,))
    w2 = above_floor(hidden.points)
    L.viewer.step("the same view with object 1 removed")
    L.viewer.cloud("cloud/without_1", hidden.points[w2], hidden.labels[w2])

    # %% sensor noise on
    noisy = sensor.observe(noise=True, rng=np.random.default_rng(L.args.seed))
    w3 = above_floor(noisy.points)
    L.viewer.step("sensor noise on")
    L.viewer.cloud("cloud/noisy", noisy.points[w3], noisy.labels[w3])
    sensor.close()
    L.figure("points (clean)", len(obs.points))
    L.figure("points dropped by the sensor model (%)", 100 * (1 - len(noisy.points) / len(obs.points)))
