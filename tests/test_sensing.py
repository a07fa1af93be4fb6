import numpy as np
import torch
from helpers import box_surface_distance, two_box_world

from toolkit.world import scene as W
from toolkit.world import sensing


def test_box_reconstructed_within_2mm():
    w = two_box_world((0.5, 0.1, 0.0), (0.55, -0.15, 0.0), s1=(0.1, 0.07, 0.12), yaw=(0.4, -0.3))
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=False)
    for k, half in ((1, np.array([0.05, 0.035, 0.06])), (2, np.array([0.03, 0.03, 0.03]))):
        pts = obs.object_cloud(k)
        assert len(pts) > 100
        p, R = w.object_pose(k)
        d = box_surface_distance(pts, p + R @ [0, 0, half[2]], R, half)
        assert d.max() < 0.002, d.max()


def test_segment_ids_match_objects():
    w = two_box_world((0.45, 0.1, 0.0), (0.6, -0.1, 0.0))
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=False)
    half = np.array([0.03, 0.03, 0.03])
    for k in (1, 2):
        p, R = w.object_pose(k)
        own = box_surface_distance(obs.object_cloud(k), p + R @ [0, 0, 0.03], R, half)
        assert own.max() < 0.002
    # points on a box's top face carry that box's id, never another's
    for k in (1, 2):
        p, R = w.object_pose(k)
        top = np.abs(obs.points[:, 2] - 0.06) < 1e-3
        inside = (np.abs(obs.points[:, :2] - p[:2]) < 0.025).all(1) & top
        assert inside.sum() > 20 and np.all(obs.labels[inside] == k)
    assert set(np.unique(obs.labels)) <= {0, 1, 2}
    assert obs.points.dtype == np.float32 and obs.points.shape[1] == 3


def test_hidden_object_render_and_noise():
    w = W.random_world(5)
    with sensing.Sensor(w) as s:
        full = s.observe()
        hidden = s.observe(hide=(1,))
        noisy = s.observe(noise=True, rng=np.random.default_rng(0))
        restored = s.observe()
    assert (full.labels == 1).sum() > 0 and (hidden.labels == 1).sum() == 0
    assert np.array_equal(restored.points, full.points)  # the world was restored
    assert len(noisy.points) < len(full.points)  # dropped pixels
    assert not np.allclose(noisy.depth[noisy.depth > 0].mean(), 0)


def test_in_view():
    w = W.random_world(5)
    with sensing.Sensor(w) as s:
        cam = s.camera()
    assert cam.in_view(np.array([[0.5, 0.0, 0.0]]))[0]
    assert not cam.in_view(np.array([[-1.0, 0.0, 2.0]]))[0]  # behind the camera
    assert not cam.in_view(np.array([[0.5, 3.0, 0.0]]))[0]  # outside the image


def test_hidden_by_agrees_with_the_renderer():
    """A box moved by 18 cm in the cloud hides the counter points that a render with the box really
    there lacks (the patch under it and its shadow), and beyond them only a band under 2.5 cm wide
    (about four pixels)."""
    from helpers import two_box_world
    from scipy.spatial import cKDTree

    from toolkit.world import sensing
    from toolkit.world.occlusion import hidden_by

    a, b, far = (0.5, 0.12, 0.0), (0.5, -0.06, 0.0), (0.72, -0.35, 0.0)
    size = (0.08, 0.06, 0.12)
    views = []
    for spot in (a, b):
        with sensing.Sensor(two_box_world(spot, far, s1=size)) as s:
            views.append(s.observe(noise=False))
    seen, truth = views
    rest = seen.points[seen.labels != 1]
    moved = seen.points[seen.labels == 1] + np.subtract(b, a).astype(np.float32)
    query = torch.as_tensor(moved)[torch.randperm(len(moved), generator=torch.Generator().manual_seed(0))[:128]]
    hidden = hidden_by(seen.camera, query[None], torch.as_tensor(rest))[0].numpy()
    lacking = cKDTree(truth.points[truth.labels == 0]).query(rest)[0] > 1e-3  # not seen with the box at b
    near_b = np.hypot(rest[:, 0] - b[0], rest[:, 1] - b[1]) < 0.3
    truly = lacking & near_b & (seen.labels[seen.labels != 1] == 0)
    assert hidden.sum() > 100
    assert (hidden & truly).sum() / truly.sum() > 0.95  # what the render lacks, it hides
    band = cKDTree(rest[truly]).query(rest[hidden & ~lacking])[0]
    assert band.max() < 0.025  # the rest lies at its edge
    assert not hidden[~near_b].any()
