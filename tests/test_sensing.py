import numpy as np

from toolkit import sensing, world as W
from helpers import box_surface_distance, two_box_world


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
    for k, other in ((1, 2), (2, 1)):
        p, R = w.object_pose(k)
        top = np.abs(obs.points[:, 2] - 0.06) < 1e-3
        inside = (np.abs((obs.points[:, :2] - p[:2])) < 0.025).all(1) & top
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
    assert np.array_equal(restored.points, full.points)   # the world was restored
    assert len(noisy.points) < len(full.points)              # dropped pixels
    assert not np.allclose(noisy.depth[noisy.depth > 0].mean(), 0)


def test_in_view():
    w = W.random_world(5)
    with sensing.Sensor(w) as s:
        cam = s.camera()
    assert cam.in_view(np.array([[0.5, 0.0, 0.0]]))[0]
    assert not cam.in_view(np.array([[-1.0, 0.0, 2.0]]))[0]      # behind the camera
    assert not cam.in_view(np.array([[0.5, 3.0, 0.0]]))[0]       # outside the image
