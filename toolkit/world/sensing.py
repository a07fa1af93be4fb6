"""RGB-D sensing: MuJoCo renders RGB, metric depth and segmentation; back-projection
through the pinhole intrinsics and the camera pose gives a world-frame cloud.

    z = depth(u, v),  p_cam = (z (u + 1/2 - c_x) / f, -z (v + 1/2 - c_y) / f, -z),
    p_world = t_cam + R_cam p_cam          (MuJoCo cameras look along -z)
"""

from dataclasses import dataclass

import cv2
import mujoco
import numpy as np
import torch

from .. import config as C

DEPTH_NOISE_BASE = 0.001  # our choice: sensor model sigma(z) = base + k z^2 (Kinect-like)
DEPTH_NOISE_QUAD = 0.0025
EDGE_DROP_JUMP = 0.02  # our choice: drop pixels whose 3x3 depth range exceeds 2 cm
EDGE_DROP_PROB = 0.5
RANDOM_DROP_PROB = 0.01
MAX_RANGE = 2.5


@dataclass
class Camera:
    K: np.ndarray  # (3, 3) intrinsics
    pos: np.ndarray  # (3,) camera centre, world frame
    R: np.ndarray  # (3, 3) camera-to-world rotation (columns: right, up, backward)
    width: int
    height: int

    def project(self, points):
        """The pinhole projection, for numpy arrays and torch tensors alike: world points (..., 3) ->
        pixel column u, pixel row v and depth z along the view axis, each (...,).

            p_cam = R^T (p - t_cam),  z = -p_cam[2],  u = f p_cam[0] / z + c_x,  v = -f p_cam[1] / z + c_y
        """
        pos, R, K = self.pos, self.R, self.K
        if isinstance(points, torch.Tensor):
            pos, R, K = (torch.as_tensor(np.asarray(a), dtype=points.dtype) for a in (pos, R, K))
        pc = (points - pos) @ R
        z = -pc[..., 2]
        zs = z.clip(1e-6)  # points behind the camera get far-off pixels; in_image() leaves them out
        return K[0, 0] * pc[..., 0] / zs + K[0, 2], -K[1, 1] * pc[..., 1] / zs + K[1, 2], z

    def in_image(self, u, v, z):
        """True where a projected point is in front of the camera and inside the image."""
        return (z > 0.05) & (u >= 0) & (u < self.width) & (v >= 0) & (v < self.height)

    def in_view(self, points):
        """Eq. 5, Pi(x): True where points are in front of the camera and inside the image."""
        return self.in_image(*self.project(points))


@dataclass
class Observation:
    depth: np.ndarray  # (H, W) float32 metres (0 = no return)
    seg: np.ndarray  # (H, W) int segment id (0 static, 1..K objects, -1 robot / nothing)
    part: np.ndarray  # (H, W) int static part id (-1 elsewhere)
    points: np.ndarray  # (N, 3) float32 world frame
    labels: np.ndarray  # (N,) int segment ids
    parts: np.ndarray  # (N,) int static part ids
    camera: Camera
    rgb: np.ndarray = None  # (H, W, 3) uint8, when asked for

    def object_cloud(self, k: int) -> np.ndarray:
        return self.points[self.labels == k]


class Sensor:
    """One renderer bound to a World's model (renderers are costly to create; reuse one)."""

    def __init__(self, world, width=C.IMAGE_W, height=C.IMAGE_H, camera="rgbd"):
        self.world, self.width, self.height, self.camera_name = world, width, height, camera
        self.renderer = mujoco.Renderer(world.model, height, width)

    def close(self):
        self.renderer.close()

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()

    def camera(self) -> Camera:
        m, d = self.world.model, self.world.data
        cid = m.camera(self.camera_name).id
        f = 0.5 * self.height / np.tan(np.deg2rad(m.cam_fovy[cid]) / 2)
        K = np.array([[f, 0, self.width / 2], [0, f, self.height / 2], [0, 0, 1.0]])
        return Camera(K, d.cam_xpos[cid].copy(), d.cam_xmat[cid].reshape(3, 3).copy(), self.width, self.height)

    def _render(self, kind):
        r = self.renderer
        r.update_scene(self.world.data, camera=self.camera_name)
        if kind == "depth":
            r.enable_depth_rendering()
        elif kind == "seg":
            r.enable_segmentation_rendering()
        out = r.render().copy()
        r.disable_depth_rendering()
        r.disable_segmentation_rendering()
        return out

    def observe(
        self, rgb: bool = False, noise: bool = False, rng: np.random.Generator | None = None, hide: tuple = ()
    ) -> Observation:
        """Render and back-project.  hide: object ids (1-based) removed for this render."""
        w = self.world
        saved = w.data.qpos.copy()
        for k in hide:
            a = w.object_qpos_adr(k)
            w.data.qpos[a : a + 3] = (0.0, 0.0, -50.0 - k)
        if hide:
            mujoco.mj_kinematics(w.model, w.data)
        depth = self._render("depth").astype(np.float32)
        seg_raw = self._render("seg")
        image = self._render("rgb") if rgb else None
        if hide:
            w.data.qpos[:] = saved
            mujoco.mj_forward(w.model, w.data)
        geom = seg_raw[..., 0]
        is_geom = (seg_raw[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (geom >= 0)
        seg = np.where(is_geom, w.geom_label[np.clip(geom, 0, None)], -1)
        part = np.where(is_geom, w.geom_part[np.clip(geom, 0, None)], -1)
        depth[(depth > MAX_RANGE) | ~is_geom] = 0.0
        if noise:
            depth = apply_sensor_noise(depth, rng if rng is not None else np.random.default_rng(0))
        cam = self.camera()
        pts, idx = backproject(depth, cam)
        labels, parts = seg.reshape(-1)[idx], part.reshape(-1)[idx]
        keep = labels >= 0  # drop the robot's points
        return Observation(depth, seg, part, pts[keep], labels[keep], parts[keep], cam, image)


def backproject(depth: np.ndarray, cam: Camera) -> tuple:
    """Depth image -> (N, 3) float32 world points of the valid pixels, and their flat pixel indices."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w]
    z = depth.reshape(-1)
    idx = np.nonzero(z > 0)[0]
    z = z[idx]
    x = (u.reshape(-1)[idx] + 0.5 - cam.K[0, 2]) / cam.K[0, 0] * z
    y = -(v.reshape(-1)[idx] + 0.5 - cam.K[1, 2]) / cam.K[1, 1] * z
    pc = np.stack([x, y, -z], 1)
    return (pc @ cam.R.T + cam.pos).astype(np.float32), idx


def apply_sensor_noise(depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A Kinect-like sensor: sigma(z) = a + b z^2 Gaussian noise, dropped pixels at depth edges."""
    d = depth.copy()
    valid = d > 0
    kernel = np.ones((3, 3), np.uint8)
    big = np.where(valid, d, 0).astype(np.float32)
    small = np.where(valid, d, 1e3).astype(np.float32)
    jump = cv2.dilate(big, kernel) - cv2.erode(small, kernel)
    edge = valid & (jump > EDGE_DROP_JUMP)
    drop = (edge & (rng.random(d.shape) < EDGE_DROP_PROB)) | (rng.random(d.shape) < RANDOM_DROP_PROB)
    sigma = DEPTH_NOISE_BASE + DEPTH_NOISE_QUAD * d**2
    d = np.where(valid, d + rng.normal(0, 1, d.shape).astype(np.float32) * sigma, 0)
    d[drop] = 0
    return d.astype(np.float32)
