"""Every collision check of pick and place: the hand, the arm and the carried object against the
points the camera saw (the scene is the segmented cloud, as everywhere in planning).

- the hand: its boxes (hand.py) at the poses above a placement (`hand_clear`) and all along a
  joint-space path (`hand_clear_along`);
- the arm: each link's collision mesh (the STL MuJoCo loaded from the URDF) taken as its convex
  hull, placed by forward kinematics on a scratch copy of the simulator's state, the points inside
  it, grown by `arm_margin`, counted (`ArmChecker`); only the robot's own geometry comes from the
  simulator;
- the carried object: its cloud held in the hand along a path (`carried_clear`).
Each allows `noise_points` points for sensor noise.
"""

import functools

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, Delaunay, cKDTree

from . import hand as H
from .settings import MOTION, MotionSettings

CHECK_LINKS = ("panda_link2", "panda_link3", "panda_link4", "panda_link5", "panda_link6")  # the arm's links
# checked against the scene (the gripper has its boxes); with link7 where the hand moves in joint space
WITH_WRIST = CHECK_LINKS + ("panda_link7",)


class ArmChecker:
    """The arm's links against points: would an arm configuration run into the scene?"""

    def __init__(self, world, links=CHECK_LINKS, s: MotionSettings = MOTION):
        m = world.model
        self.model, self.data, self.arm_qpos, self.s = m, mujoco.MjData(m), world.arm_qpos, s
        self.hulls = []  # (geom id, (F, 3) face normals, (F,) offsets, bounding radius)
        names = {f"panda/{n}" for n in links}
        for g in range(m.ngeom):
            if m.body(m.geom_bodyid[g]).name not in names or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH:
                continue
            mesh = m.geom_dataid[g]
            start = m.mesh_vertadr[mesh]
            v = m.mesh_vert[start : start + m.mesh_vertnum[mesh]]  # in the geom's frame
            eq = ConvexHull(v).equations
            self.hulls.append((g, eq[:, :3], eq[:, 3], float(np.linalg.norm(v, axis=1).max())))

    def hits(self, q, points, margin=None):
        """How many of the points lie inside the links (grown by margin, s.arm_margin unless given) at
        arm configuration q."""
        margin = self.s.arm_margin if margin is None else margin
        self.data.qpos[self.arm_qpos] = q
        mujoco.mj_kinematics(self.model, self.data)
        n = 0
        for g, normals, offsets, radius in self.hulls:
            p, R = self.data.geom_xpos[g], self.data.geom_xmat[g].reshape(3, 3)
            near = points[np.einsum("ij,ij->i", points - p, points - p) < (radius + margin) ** 2]
            if len(near):
                local = (near - p) @ R  # world -> geom frame
                n += int(np.all(local @ normals.T + offsets <= margin, axis=1).sum())
        return n

    def clear(self, qs, points, allowed=None):
        """Every configuration of the path qs holds at most `allowed` points (s.noise_points unless given)."""
        allowed = self.s.noise_points if allowed is None else allowed
        return all(self.hits(q, points) <= allowed for q in qs)


def hand_clear(X_WGplace, width, scene, s: MotionSettings = MOTION) -> bool:
    """The gripper (fingers, hand, wrist) at the standoff and release poses above a placement
    (X_WGplace: the TCP where it sets the object down) holds no scene points, s.noise_points for
    sensor noise: the hand must not come down on the anchor or a neighbour."""
    for dz in (s.standoff, s.release):
        X = X_WGplace.copy()
        X[2, 3] += dz
        if H.count_collisions(X, width, scene, s=s) > s.noise_points:
            return False
    return True


def hand_clear_along(ik, qs, width, tree: cKDTree, s: MotionSettings = MOTION) -> bool:
    """The open gripper's boxes (the fingers s.finger_clearance wider) hold at most s.noise_points
    of the tree's points all along the joint-space path through qs, checked every s.hand_step
    radians of the joint that moves most (the arm's links are ArmChecker's)."""
    boxes = H.gripper_boxes(width, s.finger_clearance, s)
    points = tree.data
    for q0, q1 in zip(qs[:-1], qs[1:]):
        n = int(np.ceil(np.abs(np.subtract(q1, q0)).max() / s.hand_step)) + 1
        for q in np.linspace(q0, q1, max(n, 2)):
            X_WG = ik.fk(q)
            near = points[tree.query_ball_point(X_WG[:3, 3], H.HAND_REACH)]
            if len(near) > s.noise_points and H.count_collisions(X_WG, width, near, boxes) > s.noise_points:
                return False
    return True


def carried_clear(ik, qs, X_WG, cloud, obstacles, margin=None, s: MotionSettings = MOTION) -> bool:
    """The object held at grasp X_WG (its cloud as seen), carried along the joint path qs, keeps
    `margin` (s.carry_margin unless given) from the obstacle points (an array, or a cKDTree of them
    built once for many calls) and holds none inside its cloud's convex hull, at every configuration
    (s.noise_points allowed for sensor noise).  The hull matters: the cloud is the object's surface,
    so an edge that cuts into the carried object can lie more than `margin` from every point of it
    (the large box's top edge can cut into a carton)."""
    margin = s.carry_margin if margin is None else margin
    tree = obstacles if isinstance(obstacles, cKDTree) else cKDTree(np.asarray(obstacles).reshape(-1, 3))
    if tree.n == 0:
        return True
    p_G, hull, planes, mid, radius = _held(np.asarray(cloud, float).tobytes(), np.asarray(X_WG, float).tobytes())
    for q in qs:
        X = ik.fk(q)
        d, _ = tree.query(p_G @ X[:3, :3].T + X[:3, 3], distance_upper_bound=margin)
        near = int(np.isfinite(d).sum())
        close = tree.query_ball_point(X[:3, :3] @ mid + X[:3, 3], radius)  # obstacle points that may lie inside
        if close:
            near += int(inside_hull(hull, planes, H.in_hand(X, tree.data[close])).sum())
        if near > s.noise_points:
            return False
    return True


@functools.lru_cache(maxsize=MOTION.grasps_tried)
def _held(cloud: bytes, X_WG: bytes) -> tuple:
    """The held object in the TCP frame, where it stays while carried: its points, their
    triangulation and its faces' planes, its centre and radius; made once for a cloud and a grasp
    (the checks of the grasps tried share them over every placement)."""
    cloud, X_WG = np.frombuffer(cloud).reshape(-1, 3), np.frombuffer(X_WG).reshape(4, 4)
    X_GW = np.linalg.inv(X_WG)
    p_G = cloud @ X_GW[:3, :3].T + X_GW[:3, 3]
    hull, mid = Delaunay(p_G), p_G.mean(0)
    return p_G, hull, hull_planes(hull, mid), mid, float(np.linalg.norm(p_G - mid, axis=1).max())


HULL_TOL = 1e-9  # (m) a point this far or less outside a face's plane is left to the triangulation to judge


def hull_planes(tri: Delaunay, inside: np.ndarray) -> np.ndarray:
    """The planes of the triangulation's outer faces, (F, 4) rows (n, d) with n a unit normal and
    n . x + d > 0 outside (`inside` is a point within the hull); a degenerate face's row is zero."""
    a, b, c = (tri.points[tri.convex_hull[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 1e-12, n / np.maximum(length, 1e-12), 0.0)
    d = -(n * a).sum(1)
    out = np.where(n @ inside + d > 0, -1.0, 1.0)[:, None]  # each normal turned away from `inside`
    return np.c_[n, d] * out


def inside_hull(tri: Delaunay, planes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Which points lie in the triangulation (its find_simplex >= 0); those outside a face's plane
    by more than HULL_TOL are outside without the triangulation's search."""
    maybe = np.all(points @ planes[:, :3].T + planes[:, 3] <= HULL_TOL, axis=1)
    found = np.zeros(len(points), bool)
    if maybe.any():
        found[maybe] = tri.find_simplex(points[maybe]) >= 0
    return found
