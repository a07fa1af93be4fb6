"""Grasps on open containers (mugs, pitchers, bowls): across the rim's wall, and across a handle.

A container shows a ring of points near its top with no points near the axis.  The rim grasps sit
on the circle fitted to the ring (a handle and a one-sided view pull the top face's middle off the
axis), at `rim_angles` angles, where the wall is seen (`rim_seen` points within `rim_spot` of the
spot) and the outer finger clears any handle (`handle_clear`); each also with the hand leaning by
`tilts` to either side (its body then clears a taller neighbour).  A handle (`rim_seen` ring points
more than `rim_fit_tol` outside the circle) is taken from above, the fingers closing across it
halfway out.  Poses are X_WG, as in grasp.py.
"""

import numpy as np

from . import hand as H
from .hand import DOWN, frame
from .settings import MotionSettings


def ring_circle(xy, s: MotionSettings):
    """The circle through the rim's points, (centre, radius): least squares on x^2 + y^2 = 2ax + 2by
    + k, fitted again without the points more than s.rim_fit_tol off it (a handle)."""
    keep = np.ones(len(xy), bool)
    for _ in range(3):
        A = np.c_[2 * xy[keep], np.ones(keep.sum())]
        (a, b, k), *_ = np.linalg.lstsq(A, (xy[keep] ** 2).sum(1), rcond=None)
        centre, radius = np.array([a, b]), float(np.sqrt(max(k + a * a + b * b, 0.0)))
        keep = np.abs(np.linalg.norm(xy - centre, axis=1) - radius) < s.rim_fit_tol
        if keep.sum() < 10:
            break
    return centre, radius


def _hollow(ring, centre, radius, s: MotionSettings):
    """The ring's radii about the vertical axis through `centre`, where that axis is hollow (at most
    5% of the ring's points within 0.4 of its radius, which is at least 3 cm) and the ring is a thin
    wall (half its points, a handle's aside, within s.rim_wall of the circle: a banana's thick arc
    is not); else None."""
    r = np.linalg.norm(ring[:, :2] - centre, axis=1)
    wall = r <= radius + s.rim_fit_tol  # not a handle's
    thin = np.median(np.abs(r[wall] - radius)) <= s.rim_wall
    return r if thin and r.max() >= 0.03 and (r < 0.4 * r.max()).mean() <= 0.05 else None


def _on_rim(cloud, ring, centre, radius, outside, top, s: MotionSettings) -> list:
    """("rim" | "tilted_rim", X_WG, width) on the circle where the wall is seen and no handle is ahead."""
    rel = ring[:, :2] - centre
    out = []
    for k in range(s.rim_angles):
        a = 2 * np.pi * k / s.rim_angles
        u = np.array([np.cos(a), np.sin(a), 0.0])
        spot = centre + radius * u[:2]
        seen = np.linalg.norm(ring[:, :2] - spot, axis=1) < s.rim_spot
        ahead = (np.abs(rel @ np.array([-u[1], u[0]])) < s.handle_clear) & (rel @ u[:2] > 0)
        if seen.sum() < s.rim_seen or (ahead & outside).any():
            continue
        point = np.array([*spot, top - s.rim_depth])
        out.append(("rim", frame(DOWN, u, point), s.rim_width))
        lean = np.array([-u[1], u[0], 0.0])  # the hand leans square to the closing line, as a tilted top grasp
        for tilt in s.tilts:
            for side in (1.0, -1.0):
                X = frame(side * np.sin(tilt) * lean + np.array([0, 0, -np.cos(tilt)]), u, point)
                if H.hand_on_object(X, cloud) <= s.noise_points:
                    out.append(("tilted_rim", X, s.rim_width))
    return out


def _across_handle(rel, outside, centre, radius, top, s: MotionSettings) -> list:
    """("handle", X_WG, width) from above, halfway out along the handle, where it fits the opening."""
    h = rel[outside]
    u = h.mean(0) / np.linalg.norm(h.mean(0))  # the handle's direction from the axis
    across = np.array([-u[1], u[0]])
    spot = centre + 0.5 * (radius + (h @ u).max()) * u
    width = 2 * np.abs((h - (spot - centre)) @ across).max()
    if width >= H.MAX_OPENING - 2 * s.min_margin:
        return []
    return [("handle", frame(DOWN, np.r_[across, 0.0], np.array([*spot, top - s.rim_depth])), width)]


def rim_grasps(cloud, top, s: MotionSettings) -> tuple:
    """([(kind, X_WG, width)], the rim's radius): the grasps of an open container (the module's
    docstring), or ([], 0.0) where the cloud is not one."""
    ring = cloud[cloud[:, 2] > top - s.rim_band]
    if len(ring) < 20:
        return [], 0.0
    centre, radius = ring_circle(ring[:, :2], s)
    r = _hollow(ring, centre, radius, s)
    if r is None:
        return [], 0.0
    rel = ring[:, :2] - centre
    outside = np.linalg.norm(rel, axis=1) > radius + s.rim_fit_tol  # a handle's points
    out = _on_rim(cloud, ring, centre, radius, outside, top, s)
    if outside.sum() >= s.rim_seen:
        out += _across_handle(rel, outside, centre, radius, top, s)
    return out, float(r.max())
