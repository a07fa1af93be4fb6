"""A sensed scene saved to disk (`plan --save`) and loaded again (`plan --scene`), checked on load.

The file is a NumPy .npz without pickled objects: the segmented cloud, the camera, the task's
query, anchor and goal, and (for naming objects by what the camera saw) each segment's mean
colour in the RGB image.  Loading checks every key, shape, dtype and value, and names the file
and what is wrong when one is off.
"""

import os
import zipfile
from dataclasses import dataclass

import numpy as np

from .sensing import Camera

KEYS = {
    "points": "(N, 3) float",
    "labels": "(N,) int",
    "query": "int",
    "anchor": "int",
    "goal": "text",
    "cam_K": "(3, 3) float",
    "cam_pos": "(3,) float",
    "cam_R": "(3, 3) float",
    "width": "int",
    "height": "int",
}
OPTIONAL = {"colours": "(M, 4) float: segment id, mean r, g, b"}
MAX_EXTENT = 10.0  # our choice (m): a kitchen's cloud lies within 10 m of the robot's base
MAX_IMAGE = 4096  # our choice: a camera image at most 4096 pixels a side
MAX_POINTS = 1_000_000  # our choice: a sensed cloud of at most a million points


@dataclass
class SavedScene:
    points: np.ndarray
    labels: np.ndarray
    camera: Camera
    query: int
    anchor: int
    goal: tuple
    colours: dict | None = None  # segment id -> mean RGB (0-1) in the image; None if not saved


def save(path, points, labels, camera, query, anchor, goal, colours: dict | None = None) -> str:
    """Write the scene to `path` (".npz" added where it lacks it, as NumPy does); returns the path written."""
    path = path if str(path).endswith(".npz") else f"{path}.npz"
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    rows = [(k, *rgb) for k, rgb in sorted((colours or {}).items())]
    np.savez_compressed(
        path,
        points=np.asarray(points, np.float32),
        labels=np.asarray(labels),
        query=query,
        anchor=anchor,
        goal=",".join(goal),
        cam_K=camera.K,
        cam_pos=camera.pos,
        cam_R=camera.R,
        width=camera.width,
        height=camera.height,
        colours=np.array(rows, np.float64).reshape(-1, 4),
    )
    return path


def _fail(path, what):
    raise ValueError(f"scene file {path!r}: {what}")


def _array(z, path, key, shape, kind):
    x = z[key]
    if kind == "f" and x.dtype.kind not in "f":
        _fail(path, f"{key} must be {(KEYS | OPTIONAL)[key]}, not {x.dtype}")
    if kind == "i" and x.dtype.kind not in "iu":
        _fail(path, f"{key} must be {(KEYS | OPTIONAL)[key]}, not {x.dtype}")
    if shape is not None and (x.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, x.shape))):
        _fail(path, f"{key} must be {(KEYS | OPTIONAL)[key]}, not of shape {x.shape}")
    if kind == "f" and not np.isfinite(x).all():
        _fail(path, f"{key} holds NaN or infinite values")
    return x


def _check_camera(path, K, R):
    """A pinhole K (positive focal lengths, last row 0 0 1) and a rotation R (R R^T = I, det R = 1)."""
    if not (K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], (0, 0, 1))):
        _fail(path, f"cam_K is not a camera matrix (focal lengths {K[0, 0]:g}, {K[1, 1]:g}; last row {K[2].tolist()})")
    if not (np.allclose(R @ R.T, np.eye(3), atol=1e-4) and np.linalg.det(R) > 0):
        _fail(path, "cam_R is not a rotation (R R^T must be the identity and det R = 1)")


def load(path) -> SavedScene:
    """The scene in `path` (or path + ".npz", as `save` names it), checked (see the module's docstring)."""
    if not os.path.exists(path) and os.path.exists(f"{path}.npz"):
        path = f"{path}.npz"
    if os.path.isdir(path):
        _fail(path, "is a folder: give the .npz file `plan --save` wrote")
    try:
        z = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise FileNotFoundError(f"scene file {path!r} not found") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
        _fail(path, f"not a scene saved by `plan --save` ({type(e).__name__}: the file is damaged or of another kind)")
    if not isinstance(z, np.lib.npyio.NpzFile):
        _fail(path, "not a scene saved by `plan --save` (a single array, not an .npz of named arrays)")
    with z:
        missing = [k for k in KEYS if k not in z.files]
        if missing:
            _fail(path, f"missing {', '.join(missing)} (a scene file holds {', '.join(KEYS)})")
        try:
            pts = _array(z, path, "points", (None, 3), "f").astype(np.float32)
            labels = _array(z, path, "labels", (None,), "i").astype(np.int64)
            K, pos, R = (
                _array(z, path, k, s, "f") for k, s in (("cam_K", (3, 3)), ("cam_pos", (3,)), ("cam_R", (3, 3)))
            )
            query, anchor, width, height = (
                int(_array(z, path, k, (), "i")) for k in ("query", "anchor", "width", "height")
            )
            goal = str(z["goal"])
            colours = None
            if "colours" in z.files:
                c = _array(z, path, "colours", (None, 4), "f")
                colours = {int(r[0]): tuple(float(v) for v in r[1:]) for r in c} or None
        except ValueError as e:
            if str(e).startswith("scene file"):
                raise
            _fail(path, f"an entry cannot be read ({e})")
    if len(labels) != len(pts):
        _fail(path, f"{len(pts)} points but {len(labels)} labels")
    if not (1 <= width <= MAX_IMAGE and 1 <= height <= MAX_IMAGE):
        _fail(path, f"the camera's image is {width} x {height} pixels (at most {MAX_IMAGE} a side)")
    if len(pts) > MAX_POINTS or (len(pts) and np.abs(pts).max() > MAX_EXTENT):
        far = float(np.abs(pts).max()) if len(pts) else 0.0
        _fail(path, f"{len(pts)} points reaching {far:.3g} m from the robot (a kitchen's lie within {MAX_EXTENT:g} m)")
    _check_camera(path, K, R)
    goal = tuple(g for g in goal.split(",") if g)
    return SavedScene(pts, labels, Camera(K, pos, R, width, height), query, anchor, goal, colours)
