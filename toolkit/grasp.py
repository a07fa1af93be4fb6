"""Antipodal grasps for the Panda's parallel gripper on a segmented object cloud.

Candidates come from top approaches (closing direction at 12 angles in the horizontal
plane) and side approaches (horizontal, from the robot's side); each is kept if the
cloud's width across the fingers fits the opening, the gripper's boxes hold no scene
points, and placo reaches both the pregrasp and the grasp.  The TCP frame: z = approach,
y = closing direction (the fingers slide along the hand's y), x = y cross z.
"""
from dataclasses import dataclass

import numpy as np

MAX_OPENING = 0.08        # Panda: 2 x 4 cm finger travel
WIDTH_MARGIN = 0.007      # our choice: clearance left on each side of the object
PREGRASP = 0.10           # our choice: pregrasp 10 cm back along the approach
TOP_DEPTH = 0.03          # our choice: fingertips 3 cm below the object's top


@dataclass
class Grasp:
    T: np.ndarray         # (4, 4) TCP pose in the world frame
    width: float          # object width across the fingers (m)
    kind: str             # "top" or "side"
    score: float
    collisions: int = 0

    def pregrasp(self):
        T = self.T.copy()
        T[:3, 3] -= PREGRASP * T[:3, 2]
        return T


def _frame(approach, closing, center):
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    T = np.eye(4)
    T[:3, :3] = np.stack([np.cross(y, z), y, z], 1)
    T[:3, 3] = center
    return T


def gripper_boxes(width):
    """Boxes (lo, hi) in the TCP frame: two fingers and the hand (our simplified Panda gripper)."""
    half = min(width / 2 + WIDTH_MARGIN, MAX_OPENING / 2)
    return [(np.array([-0.011, half, -0.045]), np.array([0.011, half + 0.02, 0.01])),
            (np.array([-0.011, -half - 0.02, -0.045]), np.array([0.011, -half, 0.01])),
            (np.array([-0.03, -0.105, -0.12]), np.array([0.03, 0.105, -0.045]))]


def count_collisions(T, width, scene_points):
    local = (scene_points - T[:3, 3]) @ T[:3, :3]
    return int(sum(np.all((local >= lo) & (local <= hi), axis=1).sum() for lo, hi in gripper_boxes(width)))


def _width(cloud, T):
    """Extent along the closing axis of the points the fingers pass on their way in (a 3 cm wide
    band across the closing line, from 10 cm before the TCP to 1.5 cm past it), and the midpoint."""
    local = (cloud - T[:3, 3]) @ T[:3, :3]
    slab = (local[:, 2] > -0.10) & (local[:, 2] < 0.015) & (np.abs(local[:, 0]) < 0.015)
    if slab.sum() < 5:
        return None, None
    y = local[slab, 1]
    return float(y.max() - y.min()), float((y.max() + y.min()) / 2)


def candidates(cloud, support_z=None):
    """Top and side grasp candidates for an object cloud (N, 3)."""
    c = cloud.mean(0)
    top = np.percentile(cloud[:, 2], 98)
    bottom = support_z if support_z is not None else cloud[:, 2].min()
    height = top - bottom
    out = []
    for k in range(12):
        th = np.pi * k / 12
        closing = np.array([np.cos(th), np.sin(th), 0.0])
        z = max(top - TOP_DEPTH, bottom + 0.5 * height)
        out.append(("top", _frame(np.array([0, 0, -1.0]), closing, np.array([c[0], c[1], z]))))
    radial = np.array([c[0], c[1], 0.0])
    radial /= max(np.linalg.norm(radial), 1e-9)
    for tilt in (0.0, 0.35):                          # horizontal and slightly downward
        approach = radial * np.cos(tilt) + np.array([0, 0, -np.sin(tilt)])
        closing = np.cross([0, 0, 1.0], radial)
        z = max(bottom + 0.5 * height, bottom + 0.03)
        out.append(("side", _frame(approach, closing, np.array([c[0], c[1], z]))))
    grasps = _rim_grasps(cloud, c, top)
    for kind, T in out:
        w, mid = _width(cloud, T)
        if w is None or not (0.005 < w < MAX_OPENING - 2 * WIDTH_MARGIN):
            continue
        T[:3, 3] += mid * T[:3, 1]                    # centre the fingers on the object
        score = (1.0 if kind == "top" else 0.6) - 2.0 * w
        grasps.append(Grasp(T, w, kind, score))
    return grasps


def _rim_grasps(cloud, c, top):
    """Open containers (mugs, pitchers, bowls): top grasps that straddle the rim's wall.
    A container shows a ring of points near its top with no points near the axis."""
    ring = cloud[cloud[:, 2] > top - 0.012]
    r = np.linalg.norm(ring[:, :2] - c[:2], axis=1)
    if len(ring) < 20 or r.max() < 0.03 or (r < 0.4 * r.max()).mean() > 0.05:
        return []
    out = []
    for k in range(8):
        u = np.array([np.cos(np.pi * k / 4), np.sin(np.pi * k / 4), 0.0])
        along = (ring[:, :2] - c[:2]) @ u[:2]
        near = ring[np.abs((ring[:, :2] - c[:2]) @ np.array([-u[1], u[0]])) < 0.01]
        if len(near) < 3:
            continue
        reach = ((near[:, :2] - c[:2]) @ u[:2]).max()
        if reach < 0.6 * r.max():
            continue
        center = np.array([*(c[:2] + (reach - 0.004) * u[:2]), top - 0.02])
        out.append(Grasp(_frame(np.array([0, 0, -1.0]), u, center), 0.012, "rim", 0.8))
    return out


def plan_grasps(cloud, scene_points, ik, q_seed, support_z=None, max_keep=5):
    """Collision-free, reachable grasps ranked by score: [(grasp, q_pregrasp, q_grasp)]."""
    ranked = []
    for g in sorted(candidates(cloud, support_z), key=lambda g: -g.score):
        g.collisions = count_collisions(g.T, g.width, scene_points) + count_collisions(g.pregrasp(), g.width, scene_points)
        if g.collisions > 3:                          # our choice: tolerate a few noisy points
            continue
        for flip in (False, True):                    # a parallel gripper is symmetric about its approach
            T = g.T.copy()
            if flip:
                T[:3, :2] *= -1
            gg = Grasp(T, g.width, g.kind, g.score, g.collisions)
            pre = ik.solve(gg.pregrasp(), q_seed)
            if not pre.ok:
                continue
            at = ik.solve(gg.T, pre.q)
            if at.ok:
                ranked.append((gg, pre.q, at.q))
                break
        if len(ranked) >= max_keep:
            break
    return ranked
