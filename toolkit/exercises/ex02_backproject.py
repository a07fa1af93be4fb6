"""Exercise 02: a depth image back to a world-frame point cloud (the pinhole camera, inverted)."""

import numpy as np

from ..world import predicates as P
from ..world.sensing import backproject

NUMBER, NAME = "02", "backproject"

STARTER = '''"""Exercise 02 (lesson 02, RGB-D to a point cloud): back-project a depth image.

The camera renders a depth image: depth[v, u] is how far in front of the camera (along its viewing
axis) the surface at pixel row v, column u lies, in metres; 0 where nothing was seen.  Turn it
into the world-frame points the rest of the toolkit works on.

Grade it: python -m toolkit check 02 --file THIS_FILE
"""

import numpy as np


def backproject(depth: np.ndarray, cam) -> tuple:
    """depth (H, W) -> (points (N, 3) float32 in the world frame, their flat pixel indices (N,)),
    for the pixels with depth > 0, in the image's row-major order (index = v * W + u).

    cam.K (3, 3): intrinsics: f_x = K[0, 0], f_y = K[1, 1], c_x = K[0, 2], c_y = K[1, 2].
    cam.R (3, 3): the camera-to-world rotation; its columns are the camera's right, up and backward
    axes (the OpenGL camera looks along its -z).  cam.pos (3,): the camera's centre in the world.

    In the camera's frame, the pixel's centre (u + 0.5, v + 0.5) at depth z lies at
        x = (u + 0.5 - c_x) / f_x * z,   y = -(v + 0.5 - c_y) / f_y * z   (rows grow downward),
        and -z (in front of the camera is its -z);
    then p_world = R @ p_camera + pos.

    Hints: np.mgrid[0:H, 0:W] gives (v, u); np.nonzero(depth.reshape(-1) > 0)[0] the indices.
    """
    raise NotImplementedError
'''


def _camera_frame(points, cam):
    return (np.asarray(points, float) - cam.pos) @ cam.R


def _why(got, want, cam, depth) -> str:
    """Which convention the student's points break, from how they sit in the camera's frame."""
    g, w = _camera_frame(got, cam), _camera_frame(want, cam)
    if np.allclose(np.asarray(got, float), w, atol=1e-3):
        return "your points are in the camera's frame: rotate by cam.R and add cam.pos (p_world = R p_camera + pos)"
    if np.allclose((np.asarray(got, float) - cam.pos) @ cam.R.T, w @ cam.R.T @ cam.R.T, atol=1e-3):
        return "your rotation is transposed: cam.R maps camera to world, p_world = R @ p_camera + pos"
    if np.allclose(g[:, 2], -w[:, 2], atol=1e-3):
        return "your points lie behind the camera: it looks along its -z, so a point at depth z has z_camera = -z"
    if np.allclose(g[:, 1], -w[:, 1], atol=1e-3):
        return (
            "your cloud is upside down: image rows grow downward, the camera's y upward: y = -(v + 0.5 - c_y) / f_y * z"
        )
    if np.allclose(g[:, :2], w[:, :2] - 0.5 * w[:, 2:3] / np.diag(cam.K)[:2] * [-1, 1], atol=1e-4) or np.allclose(
        g[:, :2], w[:, :2] + 0.5 * w[:, 2:3] / np.diag(cam.K)[:2] * [-1, 1], atol=1e-4
    ):
        return "your points are half a pixel off: a pixel's centre is at (u + 0.5, v + 0.5)"
    k = int(np.argmax(np.linalg.norm(np.asarray(got, float) - want, axis=1)))
    return f"point {k} is {1000 * np.linalg.norm(np.asarray(got[k], float) - want[k]):.1f} mm from where it belongs"


def cases(student):
    from .stage import tasks_with_goal

    for s, task in tasks_with_goal(("left_of", "right_of"), 3):
        depth, cam = task.obs.depth, task.obs.camera
        want, want_idx = backproject(depth.copy(), cam)
        got = student(depth.copy(), cam)
        if not (isinstance(got, tuple) and len(got) == 2):
            yield False, f"task {s}: return (points, indices), not {type(got).__name__}"
            continue
        pts, idx = np.asarray(got[0]), np.asarray(got[1])
        if pts.shape != want.shape or idx.shape != want_idx.shape:
            yield (
                False,
                (
                    f"task {s}: you returned {len(pts)} points and {len(idx)} indices; the camera saw"
                    f" {len(want)} pixels with depth > 0 (depth 0 is no return: leave those out)"
                ),
            )
            continue
        if not np.array_equal(idx, want_idx):
            yield False, f"task {s}: your pixel indices are not the valid pixels in row-major order (v * W + u)"
            continue
        ok = np.allclose(pts, want, atol=1e-4)
        yield ok, f"task {s} ({depth.shape[1]}x{depth.shape[0]} pixels): {_why(pts, want, cam, depth)}"


def pipeline(student, out):
    """The rule predicates of every seen pair, on the student's clouds and on the sensor's."""
    from .stage import tasks_with_goal

    same = total = 0
    for _, task in tasks_with_goal(("left_of", "right_of"), 3):
        obs = task.obs
        seg = obs.seg.reshape(-1)
        theirs = {}
        for who, (pts, idx) in (
            ("toolkit", backproject(obs.depth, obs.camera)),
            ("yours", student(obs.depth, obs.camera)),
        ):
            labels = seg[np.asarray(idx)]
            theirs[who] = {k: np.asarray(pts)[labels == k] for k in range(1, task.world.n_objects + 1)}
        pairs = [p for p in P.visible_pairs(obs.labels, task.world.n_objects)]
        a, b = P.baseline(theirs["toolkit"], pairs), P.baseline(theirs["yours"], pairs)
        same, total = same + int((a == b).all(1).sum()), total + len(pairs)
    return f"the rule predicates of {same} of {total} seen pairs are the same on your clouds as on the sensor's", None
