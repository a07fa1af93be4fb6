"""The rigid motion M(delta) that moves the query, and the transform operator T(Z, x_i (+) delta) (Eq. 2).

delta = (dx, dy, dz, dyaw): the query's new centroid is o_j + (dx, dy, dz), and the query
is turned by dyaw about the vertical axis through its own centroid o_i:

    M(delta): p -> R_z(dyaw) (p - o_i) + o_j + delta_xyz
    x_i (+) delta = M(delta) x_i
    T(Z, x_i (+) delta) = (Z minus the query's points)  U  (x_i (+) delta)

One motion, in the three forms its users need, side by side: `place` moves clouds for a batch of
deltas in torch (the planner scores hundreds at once); `motion` is the same motion as one 4x4
matrix (execution moves grasp poses and clouds with it); `body_pose_after` applies it to a
MuJoCo body's pose (the judge teleports the simulated object with it).
"""

import numpy as np
import torch


def rotz(yaw: torch.Tensor) -> torch.Tensor:
    """(B,) -> (B, 3, 3) rotations about z."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    z, o = torch.zeros_like(c), torch.ones_like(c)
    return torch.stack([torch.stack([c, -s, z], -1), torch.stack([s, c, z], -1), torch.stack([z, z, o], -1)], -2)


def place(query, anchor_centroid, delta, o_i=None) -> torch.Tensor:
    """M(delta) for a batch: query (N, 3), anchor_centroid o_j (3,), delta (B, 4) -> (B, N, 3).
    o_i: the centroid the turn is about (default the query's own); pass the cloud's centroid to move
    other points with the cloud (its footprint, planning.seen_scene)."""
    query = torch.as_tensor(query, dtype=torch.float32)
    delta = torch.as_tensor(delta, dtype=torch.float32)
    o_i = query.mean(0) if o_i is None else torch.as_tensor(o_i, dtype=torch.float32)
    target = torch.as_tensor(anchor_centroid, dtype=torch.float32) + delta[:, :3]
    return (query - o_i) @ rotz(delta[:, 3]).transpose(1, 2) + target.unsqueeze(1)


def motion(delta, o_i, o_j) -> np.ndarray:
    """M(delta) for one delta, as a 4x4: p -> R_z(dyaw) (p - o_i) + o_j + delta_xyz."""
    c, s = np.cos(delta[3]), np.sin(delta[3])
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = np.asarray(o_j) + np.asarray(delta[:3]) - R @ np.asarray(o_i)
    return M


def transform_scene(points, labels, query_id: int, moved) -> tuple:
    """T(Z, x_i (+) delta) for one delta: the query's old points removed, the moved ones added (same id)."""
    points, labels = np.asarray(points), np.asarray(labels)
    keep = labels != query_id
    moved = np.asarray(moved, points.dtype)
    return np.concatenate([points[keep], moved]), np.concatenate(
        [labels[keep], np.full(len(moved), query_id, labels.dtype)]
    )


def body_pose_after(delta, body_pos, body_quat, cloud_centroid, anchor_centroid) -> tuple:
    """M(delta) applied to a MuJoCo body frame: the body pose (pos, quat w-x-y-z) that realises delta,
    p -> R_z(dyaw) (p - o_i) + o_j + delta_xyz on its position, R_z(dyaw) composed with its rotation."""
    from scipy.spatial.transform import Rotation

    Rz = Rotation.from_euler("z", float(delta[3]))
    pos = Rz.apply(np.asarray(body_pos) - cloud_centroid) + (np.asarray(anchor_centroid) + np.asarray(delta[:3]))
    x, y, z, w = (Rz * Rotation.from_quat(np.r_[body_quat[1:], body_quat[0]])).as_quat()
    return pos, np.array([w, x, y, z])
