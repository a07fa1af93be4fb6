"""The transform operator T(Z, x_i (+) delta) (Eq. 2).

delta = (dx, dy, dz, dyaw): the query's new centroid is o_j + (dx, dy, dz), and the query
is turned by dyaw about the vertical axis through its own centroid o_i:

    x_i (+) delta = R_z(dyaw) (x_i - o_i) + o_j + delta_xyz
    T(Z, x_i (+) delta) = (Z minus the query's points)  U  (x_i (+) delta)
"""
import numpy as np
import torch


def rotz(yaw):
    """(B,) -> (B, 3, 3) rotations about z."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    z, o = torch.zeros_like(c), torch.ones_like(c)
    return torch.stack([torch.stack([c, -s, z], -1), torch.stack([s, c, z], -1), torch.stack([z, z, o], -1)], -2)


def place(query, anchor_centroid, delta, o_i=None):
    """x_i (+) delta for a batch: query (N, 3), anchor_centroid (3,), delta (B, 4) -> (B, N, 3).
    o_i: the centroid the turn is about (default the query's own); pass the cloud's centroid to move
    other points with the cloud (its footprint, support.py)."""
    query = torch.as_tensor(query, dtype=torch.float32)
    delta = torch.as_tensor(delta, dtype=torch.float32)
    o_i = query.mean(0) if o_i is None else torch.as_tensor(o_i, dtype=torch.float32)
    target = torch.as_tensor(anchor_centroid, dtype=torch.float32) + delta[:, :3]
    return (query - o_i) @ rotz(delta[:, 3]).transpose(1, 2) + target.unsqueeze(1)


def transform_scene(points, labels, query_id, moved):
    """T(Z, x_i (+) delta) for one delta: the query's old points removed, the moved ones added (same id)."""
    points, labels = np.asarray(points), np.asarray(labels)
    keep = labels != query_id
    moved = np.asarray(moved, points.dtype)
    return np.concatenate([points[keep], moved]), np.concatenate([labels[keep], np.full(len(moved), query_id, labels.dtype)])


def body_pose_after(delta, body_pos, body_quat, cloud_centroid, anchor_centroid):
    """The MuJoCo body pose that realises delta: the same rigid motion applied to the body frame."""
    from scipy.spatial.transform import Rotation
    dyaw = float(delta[3])
    Rz = Rotation.from_euler("z", dyaw)
    new_centroid = np.asarray(anchor_centroid) + np.asarray(delta[:3])
    pos = Rz.apply(np.asarray(body_pos) - cloud_centroid) + new_centroid
    q = Rz * Rotation.from_quat(np.r_[body_quat[1:], body_quat[0]])
    x, y, z, w = q.as_quat()
    return pos, np.array([w, x, y, z])
