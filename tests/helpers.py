"""Hand-built scenes for tests."""

import numpy as np

from toolkit.world import objects
from toolkit.world import scene as W


def box(sx, sy, sz, name="box"):
    return objects.ObjectSpec(name, "box", [objects._box(sx, sy, sz)], (0.8, 0.3, 0.2, 1), 0.2)


def two_box_world(p1, p2, s1=(0.06, 0.06, 0.06), s2=(0.06, 0.06, 0.06), yaw=(0.0, 0.0)):
    spec = W.SceneSpec([box(*s1), box(*s2)], np.array([[*p1, yaw[0]], [*p2, yaw[1]]], float))
    return W.build_world(spec)


def box_surface_distance(points, center, R, half):
    """Unsigned distance of points to the surface of an oriented box."""
    p = np.abs((points - center) @ R) - half
    outside = np.linalg.norm(np.maximum(p, 0), axis=1)
    inside = np.minimum(p.max(1), 0)
    return np.abs(outside + inside)
