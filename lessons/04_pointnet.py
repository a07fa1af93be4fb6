"""Lesson 04: PointNet++ on a real object cloud.

Every model of the paper reads point clouds through PointNet++ (Qi et al., 2017).  A set
abstraction layer picks M centres by farthest point sampling (FPS), gathers each centre's ball
neighbourhood (the points within radius r), and max-pools a shared MLP over it:

    h_c = max over p in ball(c) of MLP([(p - c) / r, f_p])

Two such layers and a global one turn a cloud into one embedding e(x).  We draw the FPS centres
and their neighbourhoods on a segmented object cloud, compare FPS's spread with random
sampling, and see why the toolkit's version is fast: it runs the MLP on each ball's real points
only, and in the discriminator's sparse scene region many of the padded form's slots are padding.
"""

# %% setup
import numpy as np
import torch

from toolkit.lesson import Lesson
from toolkit.models.pointnet import ball_pairs, ball_query, farthest_point_sample
from toolkit.viewer import PALETTE, crop, framing, spotlight
from toolkit.world import scene as W
from toolkit.world import sensing


def extra(ap):
    ap.add_argument("--radius", type=float, default=0.04, help="the ball query's radius (m)")


TRY_THIS = (
    "--radius 0.02",
    "Smaller balls: each holds fewer points, the balls no longer overlap, and "
    "parts of the object fall in no ball at all; the first layer then sees less of the shape.",
)

with Lesson("04_pointnet", __doc__, extra=extra, try_this=TRY_THIS) as L:
    world = W.random_world(L.args.seed)
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    k = int(np.argmax(np.bincount(obs.labels[obs.labels > 0])))  # the best-seen object
    with sensing.Sensor(world) as s:  # the start page's picture: that object, close up
        seen = s.observe(rgb=True)
    L.thumbnail(crop(spotlight(seen.rgb, seen.seg, {k: (1.0, 0.2, 0.2)}, dim=0.7), seen.seg == k))
    cloud = torch.as_tensor(obs.object_cloud(k))[None]
    L.say(f"object {k} ({world.spec.objects[k - 1].family}): {cloud.shape[1]} points")
    L.viewer.step("the scene, and the object whose cloud we read")
    L.viewer.world(world, keep=False)
    L.viewer.step("the object's segmented cloud", framing(cloud[0].numpy()))
    L.viewer.points("pointnet/cloud", cloud[0].numpy(), np.tile([0.6, 0.6, 0.6], (cloud.shape[1], 1)), 0.004)

    # %% farthest point sampling: 32 centres
    # Each new centre is the point farthest from those already chosen, so the centres cover the
    # object evenly, whatever the cloud's density (the side facing the camera is dense).
    m = L.sizes.fps_centres
    idx = farthest_point_sample(cloud, m)[0]
    centres = cloud[0, idx]
    L.viewer.step(f"{m} FPS centres")
    L.viewer.points("pointnet/centres", centres.numpy(), np.tile([1.0, 0.1, 0.1], (m, 1)), 0.012)

    # %% ball query: up to 16 neighbours within r of each centre
    # The 16 nearest points within the radius; a ball with fewer is padded with its nearest point.
    r = L.args.radius
    nbr = ball_query(cloud, centres[None], r, 16)[0]
    L.viewer.step(f"ball neighbourhoods (r = {100 * r:.0f} cm, up to 16 points), a colour each")
    for c in range(m):
        pts = cloud[0, nbr[c]].numpy()
        L.viewer.points(f"pointnet/balls/{c}", pts, np.tile(PALETTE[1 + c % 9], (len(pts), 1)), 0.007)

    # %% FPS spreads its centres farther apart than random sampling
    def min_spacing(p):
        d = torch.cdist(p, p) + torch.eye(len(p)) * 1e3
        return float(d.min())

    rand = cloud[0, torch.randperm(cloud.shape[1], generator=torch.Generator().manual_seed(0))[:m]]
    L.figure("smallest spacing of FPS centres (mm)", 1000 * min_spacing(centres))
    L.figure("smallest spacing of random centres (mm)", 1000 * min_spacing(rand))

    # %% the fast path: the MLP runs on the real (centre, point) pairs, not on 16 padded slots per ball
    def saved(xyz, m, r):
        c = xyz[:, farthest_point_sample(xyz, m)[0]]
        row, _ = ball_pairs(xyz, c, r, 16)
        return 100 * (1 - len(row) / (16 * m))

    from toolkit.models.networks import local_region, resample

    obj = resample(cloud[0], 128)
    rest = torch.as_tensor(obs.points[obs.labels != k])
    region = local_region(rest, obj.mean(0)[None], 384)[0] + obj.mean(0)
    L.say("share of the padded form's MLP rows that are padding, skipped by the pair list:")
    L.figure("object cloud alone, r = 4 cm (%)", saved(cloud, m, 0.04))
    L.figure(
        "discriminator input (object + 0.5 m scene region), r = 6 cm (%)",
        saved(torch.cat([obj, region])[None], 48, 0.06),
    )
