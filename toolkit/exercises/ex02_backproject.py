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


OWN = ("toolkit.world.sensing.backproject",)


def _bp(depth, cam, half=0.5, ysign=-1.0, zsign=-1.0, world=True, transposed=False, centre="cx") -> tuple:
    """The back-projection as the docstring states it, and as a mistake would state it instead: no
    half pixel, rows not flipped, depth along +z, left in the camera's frame, R transposed, the
    image centre's coordinates swapped."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w]
    z = depth.reshape(-1)
    idx = np.nonzero(z > 0)[0]
    z = z[idx]
    cx, cy = (cam.K[0, 2], cam.K[1, 2]) if centre == "cx" else (cam.K[1, 2], cam.K[0, 2])
    x = (u.reshape(-1)[idx] + half - cx) / cam.K[0, 0] * z
    y = ysign * (v.reshape(-1)[idx] + half - cy) / cam.K[1, 1] * z
    pc = np.stack([x, y, zsign * z], 1)
    if not world:
        return pc.astype(np.float32), idx
    R = cam.R.T if transposed else cam.R
    return (pc @ R.T + cam.pos).astype(np.float32), idx


MISTAKES = [
    (lambda d, c: _bp(d, c, world=False), "your points are in the camera's frame: p_world = R @ p_camera + pos"),
    (lambda d, c: _bp(d, c, transposed=True), "your rotation is transposed: cam.R maps camera to world"),
    (
        lambda d, c: _bp(d, c, zsign=1.0),
        "your points lie behind the camera: it looks along its -z, so depth z puts a point at z_camera = -z",
    ),
    (
        lambda d, c: _bp(d, c, ysign=1.0),
        "your cloud is upside down: image rows grow downward, the camera's y upward: y = -(v + 0.5 - c_y) / f_y * z",
    ),
    (lambda d, c: _bp(d, c, half=0.0), "your points are half a pixel off: a pixel's centre is at (u + 0.5, v + 0.5)"),
    (lambda d, c: _bp(d, c, centre="swapped"), "you swapped c_x and c_y: c_x = K[0, 2] goes with the column u"),
]


def cases() -> list:
    from .stage import tasks_with_goal

    return [
        {
            "what": f"task {s} ({t.obs.depth.shape[1]}x{t.obs.depth.shape[0]} pixels)",
            "args": (t.obs.depth, t.obs.camera),
        }
        for s, t in tasks_with_goal(("left_of", "right_of"), 3)
    ]


def _parts(answer):
    if not (isinstance(answer, tuple) and len(answer) == 2):
        return None
    return np.asarray(answer[0], float), np.asarray(answer[1])


def matches(case, answer, want) -> bool:
    got = _parts(answer)
    if got is None or got[0].shape != want[0].shape or not np.array_equal(got[1], want[1]):
        return False
    return bool(np.allclose(got[0], want[0], atol=1e-4))


def judge(case, answer) -> tuple:
    what, (depth, cam) = case["what"], case["args"]
    want, want_idx = backproject(depth.copy(), cam)
    got = _parts(answer)
    if got is None:
        return False, f"{what}: return (points, indices), not {type(answer).__name__}"
    pts, idx = got
    if pts.shape != want.shape or idx.shape != want_idx.shape:
        return False, (
            f"{what}: you returned {len(pts)} points and {len(idx)} indices; the camera saw {len(want)} pixels with"
            " depth > 0 (depth 0 is no return: leave those out)"
        )
    if not np.array_equal(idx, want_idx):
        return False, f"{what}: your pixel indices are not the valid pixels in row-major order (v * W + u)"
    k = int(np.argmax(np.linalg.norm(pts - want, axis=1)))
    off = 1000 * float(np.linalg.norm(pts[k] - want[k]))
    return bool(np.allclose(pts, want, atol=1e-4)), f"{what}: point {k} is {off:.1f} mm from where it belongs"


def pipeline(student, out):
    """The rule predicates of every seen pair, on the student's clouds and on the sensor's."""
    from .stage import STAGE_TASKS, tasks_with_goal

    same = total = 0
    for _, task in tasks_with_goal(("left_of", "right_of"), STAGE_TASKS):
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
