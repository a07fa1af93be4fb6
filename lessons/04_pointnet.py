"""Lesson 04: PointNet++ on a real object cloud.

A set abstraction layer picks centres by farthest point sampling (FPS), gathers each
centre's ball neighbourhood, and max-pools a shared MLP over it.  We draw the FPS
centres and their neighbourhoods on a segmented object cloud from a rendered scene,
and compare FPS's spread with random sampling.  Last, why the toolkit's version is fast: it
runs the MLP on each ball's real points only, and in the discriminator's sparse scene region
about half of the padded form's 16 slots per ball are padding.
"""

# %% setup
import numpy as np
import torch

from toolkit.models.pointnet import ball_pairs, ball_query, farthest_point_sample
from toolkit.viewer import PALETTE, Lesson
from toolkit.world import scene as W
from toolkit.world import sensing

with Lesson("04_pointnet", __doc__) as L:
    world = W.random_world(L.args.seed)
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    k = int(np.argmax(np.bincount(obs.labels[obs.labels > 0])))  # the best-seen object
    cloud = torch.as_tensor(obs.object_cloud(k))[None]
    L.say(f"object {k} ({world.spec.objects[k - 1].family}): {cloud.shape[1]} points")
    L.viewer.step("the object's segmented cloud")
    L.viewer.points("pointnet/cloud", cloud[0].numpy(), np.tile([0.6, 0.6, 0.6], (cloud.shape[1], 1)), 0.004)

    # %% farthest point sampling: 32 centres
    m = 16 if L.quick else 32
    idx = farthest_point_sample(cloud, m)[0]
    centres = cloud[0, idx]
    L.viewer.step(f"{m} FPS centres")
    L.viewer.points("pointnet/centres", centres.numpy(), np.tile([1.0, 0.1, 0.1], (m, 1)), 0.012)

    # %% ball query: up to 16 neighbours within 4 cm of each centre
    nbr = ball_query(cloud, centres[None], 0.04, 16)[0]
    L.viewer.step("ball neighbourhoods (r = 4 cm, 16 points)")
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
