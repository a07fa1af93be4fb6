"""Antipodal grasps for the Panda's parallel gripper on a segmented object cloud.

Candidates come from top approaches (closing direction at 12 angles in the horizontal plane and
square to the faces of the top face's tightest rectangle, pads at three depths below the top),
shifted top approaches (square to the faces, 2 or 4 cm off the top face's centre along the face the
pads press on: the hand then clears a tall neighbour beside it), tilted top approaches (the same
closing lines, the hand leaning 20 or 35 degrees to either side of them: the wrist then clears a
tall neighbour or reaches a far object), side approaches (horizontal or tilted, up to 90 degrees
around the direction from the robot, and square to a face, backed off along the approach where the
hand would meet the object's near side) and, for open containers, rim grasps
across the wall on the circle fitted to the rim (upright or leaning) and one across a handle.  The
others are centred on the top face's centre (a single view sees the top whole but not the far
faces).  Each is kept if the width across the fingers fits the opening, the fingers close square to a
box's faces, the object does not widen at the fingertips, the gripper's boxes hold no scene points
(nor, for a leaning or side approach, the object's own), and placo reaches both the pregrasp (10 cm
back, or 5 cm near the edge of reach) and the grasp.  Ranked: top before tilted before side, then
rim, leaning rim and handle; narrow grips, pads near the centroid (in height and, for a shifted
grasp, across).  The TCP frame: z = approach, y = closing direction (the fingers slide along the
hand's y), x = y cross z.
"""

from dataclasses import dataclass

import numpy as np

MAX_OPENING = 0.08  # Panda: 2 x 4 cm finger travel
WIDTH_MARGIN = 0.007  # our choice: clearance left on each side of the object ...
MIN_MARGIN = 0.004  # ... or at least this much when the object nearly fills the opening
PREGRASP = 0.10  # our choice: pregrasp 10 cm back along the approach (and the retreat after release) ...
PREGRASPS = (PREGRASP, 0.05)  # ... or 5 cm where 10 cm is out of reach (a top grasp near the edge of reach)
FINGER_PAD = (-0.009, 0.0095)  # Panda finger pad along the approach axis, in the TCP frame (from the URDF's boxes)
FINGER_BACK = -0.045  # where the fingers meet the hand, in the TCP frame
HAND_BOX = ((-0.032, -0.104, -0.129), (0.032, 0.104, -0.037))  # the hand's collision mesh, bounds in the TCP frame
WRIST_BOX = ((-0.044, -0.054, -0.158), (0.044, 0.088, -0.104))  # link7's (fixed to the hand), bounds in the TCP frame
TOP_DEPTHS = (0.015, 0.03, 0.045)  # our choice: pad centre this far below the top for top grasps
TILTS = (0.35, 0.6)  # our choice: tilted top approaches lean 20 and 35 degrees off vertical ...
TILT_CLOSINGS = 4  # ... with the closing line square to the top face's sides or at 4 fixed angles
SIDE_ANGLES = (-90, -67, -45, -20, 0, 20, 45, 67, 90)  # our choice: side approaches (deg) around the robot's direction
SIDE_GAP = 0.003  # our choice: a side grasp's hand stops this far short of the object's near side, ...
SIDE_BACK = 0.03  # ... its TCP backed off the centre along the approach by at most this much (the pads stay on it)
TOP_SHIFTS = (0.02, 0.04)  # our choice: top grasps also this far off the top face's centre along the hand's narrow
# side (x), either way, where the fingers stay on the face: the hand then clears a tall neighbour there
SHIFT_EDGE = 0.02  # ... the shifted pad's centre stays this far inside the top face's end
SHIFT_COST = 3.0  # ... and its score drops by this much a metre of shift (the grip takes more torque)
MAX_TAPER = 0.004  # our choice: the object may widen by 4 mm at the fingertips ...
FINGERTIP = 0.008  # ... over their last 8 mm
PAD_HALF = 0.011  # the finger pad's half width, across the closing line (the URDF's finger box)
BOXY = 1.5  # our choice: a top face is a box's when its bounding rectangle turned 45 degrees off its
# tightest one is 1.5 times as large (seen: the cookie and macaroni boxes 1.7-1.8, round tops 1.0-1.4) ...
SQUARE_TOL = np.deg2rad(10)  # ... and the fingers then close within 10 degrees of square to its faces
FINGER_CLEARANCE = 0.004  # our choice: at the grasp and its pregrasp the fingers keep 4 mm from the
# scene's points across the approach (a neighbour's edge shows only a few points: the noise allowance
# alone would let a fingertip come down on it)


RIM_FIT_TOL = 0.01  # our choice: rim points more than 1 cm off the fitted circle (a handle) are left out of the fit
RIM_ANGLES = 16  # our choice: rim grasps at 16 angles around the rim
RIM_SPOT = 0.01  # our choice: a rim grasp needs the wall seen within 1 cm of its spot on the circle ...
RIM_SEEN = 3  # ... by at least 3 points
HANDLE_CLEAR = 0.015  # our choice: the outer finger (22 mm wide) of a rim grasp passes 4 mm clear of a handle's points

# our choice: the ranking's base by kind
KIND_SCORE = {"top": 1.0, "shifted": 1.0, "tilted": 0.95, "side": 0.9, "rim": 0.6, "tilted_rim": 0.58, "handle": 0.55}


@dataclass
class Grasp:
    T: np.ndarray  # (4, 4) TCP pose in the world frame
    width: float  # object width across the fingers (m)
    kind: str  # a key of KIND_SCORE: "top", "shifted", "tilted", "side", "rim", "tilted_rim" or "handle"
    score: float
    collisions: int = 0
    back: float = PREGRASP  # the pregrasp lies this far back along the approach
    order: int = -1  # its place among the grasps ranked_grasps found (0: the best), where it came from there

    def pregrasp(self):
        T = self.T.copy()
        T[:3, 3] -= self.back * T[:3, 2]
        return T


def _frame(approach, closing, center):
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    T = np.eye(4)
    T[:3, :3] = np.stack([np.cross(y, z), y, z], 1)
    T[:3, 3] = center
    return T


def opening(width):
    """Each finger's travel for a grasp of this width, as the gripper is opened for it: the object's
    half width and WIDTH_MARGIN, or fully open where that does not fit."""
    return min(width / 2 + WIDTH_MARGIN, MAX_OPENING / 2)


def gripper_boxes(width, clearance=0.0):
    """Boxes (lo, hi) in the TCP frame: the two fingers (grown by `clearance` across the approach),
    the hand and the wrist (link7), whose bounds come from the URDF's collision meshes (`HAND_BOX`,
    `WRIST_BOX`), the fingers opened for an object of this width (`opening`)."""
    half = opening(width)
    grow = np.array([clearance, clearance, 0.0])
    return [
        (np.array([-PAD_HALF, half, FINGER_BACK]) - grow, np.array([PAD_HALF, half + 0.02, 0.01]) + grow),
        (np.array([-PAD_HALF, -half - 0.02, FINGER_BACK]) - grow, np.array([PAD_HALF, -half, 0.01]) + grow),
        *((np.array(lo), np.array(hi)) for lo, hi in (HAND_BOX, WRIST_BOX)),
    ]


def count_collisions(T, width, scene_points, boxes=None):
    """How many points lie inside the gripper's boxes (all of `gripper_boxes`, or those given)."""
    local = (scene_points - T[:3, 3]) @ T[:3, :3]
    boxes = gripper_boxes(width) if boxes is None else boxes
    return int(sum(np.all((local >= lo) & (local <= hi), axis=1).sum() for lo, hi in boxes))


def hand_on_object(T, cloud):
    """How many of the object's own points the hand and wrist boxes hold (the fingers straddle it)."""
    return count_collisions(T, 0.0, cloud, [(np.array(lo), np.array(hi)) for lo, hi in (HAND_BOX, WRIST_BOX)])


def _backed_off(T, cloud):
    """A side grasp moved back along its approach until the hand's face is SIDE_GAP short of the
    object's near side (the pads then hold the object nearer that side); None where that takes the
    TCP more than SIDE_BACK from the centre."""
    local = (cloud - T[:3, 3]) @ T[:3, :3]
    lo, hi = np.array(HAND_BOX)
    ahead = local[np.all((local[:, :2] >= lo[:2]) & (local[:, :2] <= hi[:2]), axis=1), 2]
    if len(ahead) == 0:
        return T
    near = np.sort(ahead)[min(3, len(ahead) - 1)]  # the near side, past the sensor's few outliers
    back = hi[2] + SIDE_GAP - near
    if back <= 0:
        return T
    if back > SIDE_BACK:
        return None
    T = T.copy()
    T[:3, 3] -= back * T[:3, 2]
    return T


def _half(y):
    """The farther side's distance from the closing line's centre, ignoring the two farthest
    points (the sensor's outliers) but not the few points a thin rim leaves."""
    a = np.sort(np.abs(y))
    return float(a[-min(3, len(a))])


def _width(cloud, T):
    """Width the open fingers must straddle, centred on the TCP (points across the closing line,
    from the hand's side down to the fingertips), and whether the grip is sound: the object does
    not widen at the fingertips (a shoulder there would take the squeeze on a slope).  A single view
    misses the far faces, so the width is twice the farther visible side (objects are near symmetric
    about their top face's centre)."""
    local = (cloud - T[:3, 3]) @ T[:3, :3]
    band = local[(np.abs(local[:, 0]) < 0.02) & (local[:, 2] > -0.10) & (local[:, 2] < FINGER_PAD[1])]
    if len(band) < 5:
        return None, False
    w = 2 * _half(band[:, 1])
    above = band[band[:, 2] < FINGER_PAD[1] - FINGERTIP, 1]
    sound = len(above) < 3 or w - 2 * _half(above) < MAX_TAPER
    return w, sound


def candidates(cloud, support_z=None):
    """Top, side and rim grasp candidates for an object cloud (N, 3)."""
    top = np.percentile(cloud[:, 2], 98)
    # the centre of the top face (seen whole from above), not the cloud's mean, which a single
    # view biases toward the faces it sees
    lid = cloud[cloud[:, 2] > top - 0.015]
    c = np.array([*(np.percentile(lid[:, :2], 97, 0) + np.percentile(lid[:, :2], 3, 0)) / 2, cloud[:, 2].mean()])
    bottom = support_z if support_z is not None else cloud[:, 2].min()
    height = top - bottom
    out = []
    # a box fits the opening only when the fingers close square to its faces (a 7 cm carton turned by
    # 7.5 degrees spans 7.9 cm), so the faces' directions, from the top face's tightest rectangle, join
    # the fixed angles
    face = _face_angle(lid[:, :2])
    boxy = _rectangle_area(lid[:, :2], face + np.pi / 4) > BOXY * _rectangle_area(lid[:, :2], face)
    shallow = max(top - TOP_DEPTHS[0], bottom + 0.5 * height)  # the shifted and tilted grasps' pad height
    for depth in TOP_DEPTHS:
        z = max(top - depth, bottom + 0.5 * height)
        for th in [np.pi * k / 12 for k in range(12)] + [face, face + np.pi / 2]:
            closing = np.array([np.cos(th), np.sin(th), 0.0])
            out.append(("top", _frame(np.array([0, 0, -1.0]), closing, np.array([c[0], c[1], z]))))
    for th in (face, face + np.pi / 2):  # off-centre top grasps, square to the faces
        closing = np.array([np.cos(th), np.sin(th), 0.0])
        along = np.array([-closing[1], closing[0]])  # the hand's x: along the face the pads press on
        u = (lid[:, :2] - c[:2]) @ along
        for shift in [s for d in TOP_SHIFTS for s in (d, -d)]:
            if np.percentile(u, 3) + SHIFT_EDGE <= shift <= np.percentile(u, 97) - SHIFT_EDGE:
                centre = np.array([*(c[:2] + shift * along), shallow])
                out.append(("shifted", _frame(np.array([0, 0, -1.0]), closing, centre)))
    for th in [face, face + np.pi / 2] + [np.pi * k / TILT_CLOSINGS for k in range(TILT_CLOSINGS)]:
        closing = np.array([np.cos(th), np.sin(th), 0.0])
        lean = np.array([-closing[1], closing[0], 0.0])  # square to the closing line, in the horizontal plane
        for tilt in TILTS:
            for side in (1.0, -1.0):
                approach = side * np.sin(tilt) * lean + np.array([0, 0, -np.cos(tilt)])
                out.append(("tilted", _frame(approach, closing, np.array([c[0], c[1], shallow]))))
    radial = np.array([c[0], c[1], 0.0])
    radial /= max(np.linalg.norm(radial), 1e-9)
    facing = [
        a
        for a in (face + k * np.pi / 2 for k in range(4))  # square to a face, from the robot's side
        if np.cos(a - np.arctan2(radial[1], radial[0])) > np.cos(np.deg2rad(SIDE_ANGLES[-1]))
    ]
    for a in list(np.deg2rad(SIDE_ANGLES)) + [a - np.arctan2(radial[1], radial[0]) for a in facing]:
        r = np.array([np.cos(a) * radial[0] - np.sin(a) * radial[1], np.sin(a) * radial[0] + np.cos(a) * radial[1], 0])
        for tilt in (0.0, 0.35):  # horizontal and slightly downward
            approach = r * np.cos(tilt) + np.array([0, 0, -np.sin(tilt)])
            z = max(bottom + 0.5 * height, bottom + 0.03)
            T = _backed_off(_frame(approach, np.cross([0, 0, 1.0], r), np.array([c[0], c[1], z])), cloud)
            if T is not None:
                out.append(("side", T))
    grasps, ring_r = _rim_grasps(cloud, top)
    for kind, T in out:
        if not _square_to_faces(T, face, boxy):  # across a box's faces at a slant, a pad meets an edge
            continue
        w, sound = _width(cloud, T)
        if w is not None and ring_r > 0:
            w = max(w, 2 * ring_r)  # a container is straddled across its whole rim
        if w is None or not sound or not (0.005 < w < MAX_OPENING - 2 * MIN_MARGIN):
            continue
        if kind in ("tilted", "side") and hand_on_object(T, cloud) > 3:  # the hand would push the object
            continue
        # prefer top grasps, then tilted ones, narrow grips, and a pad close to the centroid (less torque)
        score = KIND_SCORE[kind] - 2.0 * w - 3.0 * abs(T[2, 3] - c[2]) - SHIFT_COST * np.linalg.norm(T[:2, 3] - c[:2])
        grasps.append(Grasp(T, w, kind, score))
    return grasps


def _rectangle_area(xy, th):
    """The area of the rectangle with sides along th and th + 90 degrees around the points (2nd-98th
    percentiles, for sensor noise)."""
    u = xy @ np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return float(np.prod(np.percentile(u, 98, 0) - np.percentile(u, 2, 0)))


def _face_angle(xy):
    """The direction (radians, in [0, pi/2)) of the sides of the tightest rectangle around the top
    face's points, searched in 1-degree steps."""
    return float(min(np.deg2rad(np.arange(0, 90, 1)), key=lambda th: _rectangle_area(xy, th)))


def _square_to_faces(T, face, boxy):
    """Whether grasp T's closing line is square to a box's faces (within SQUARE_TOL); always where
    the top face is not a box's."""
    off = (np.arctan2(T[1, 1], T[0, 1]) - face) % (np.pi / 2)
    return not boxy or min(off, np.pi / 2 - off) <= SQUARE_TOL


def _ring_circle(xy):
    """The circle through the rim's points, (centre, radius): least squares on x^2 + y^2 = 2ax + 2by
    + k, fitted again without the points more than RIM_FIT_TOL off it (a handle)."""
    keep = np.ones(len(xy), bool)
    for _ in range(3):
        A = np.c_[2 * xy[keep], np.ones(keep.sum())]
        (a, b, k), *_ = np.linalg.lstsq(A, (xy[keep] ** 2).sum(1), rcond=None)
        centre, radius = np.array([a, b]), float(np.sqrt(max(k + a * a + b * b, 0.0)))
        keep = np.abs(np.linalg.norm(xy - centre, axis=1) - radius) < RIM_FIT_TOL
        if keep.sum() < 10:
            break
    return centre, radius


def _hollow(ring, centre):
    """The ring's radii about the vertical axis through `centre`, where that axis is hollow (at most
    5% of the ring's points within 0.4 of its radius, which is at least 3 cm); else None."""
    r = np.linalg.norm(ring[:, :2] - centre, axis=1)
    return r if r.max() >= 0.03 and (r < 0.4 * r.max()).mean() <= 0.05 else None


def _rim_grasps(cloud, top):
    """Open containers (mugs, pitchers, bowls): top grasps that straddle the rim's wall, one across
    a handle, and the rim's radius.  A container shows a ring of points near its top with no points
    near the axis.  The rim grasps sit on the circle fitted to the ring (a handle and a one-sided
    view pull the top face's middle off the axis), at RIM_ANGLES angles, where the wall is seen (RIM_SEEN
    points within RIM_SPOT of the spot) and the outer finger clears any handle (HANDLE_CLEAR); each
    also with the hand leaning by TILTS to either side (its body then clears a taller neighbour).
    A handle (RIM_SEEN ring points more than RIM_FIT_TOL outside the circle) is taken from above,
    the fingers closing across it halfway out."""
    ring = cloud[cloud[:, 2] > top - 0.012]
    if len(ring) < 20:
        return [], 0.0
    centre, radius = _ring_circle(ring[:, :2])
    r = _hollow(ring, centre)
    if r is None:
        return [], 0.0
    rel = ring[:, :2] - centre
    outside = np.linalg.norm(rel, axis=1) > radius + RIM_FIT_TOL  # a handle's points
    out = []
    for k in range(RIM_ANGLES):
        a = 2 * np.pi * k / RIM_ANGLES
        u = np.array([np.cos(a), np.sin(a), 0.0])
        spot = centre + radius * u[:2]
        seen = np.linalg.norm(ring[:, :2] - spot, axis=1) < RIM_SPOT
        ahead = (np.abs(rel @ np.array([-u[1], u[0]])) < HANDLE_CLEAR) & (rel @ u[:2] > 0)
        if seen.sum() < RIM_SEEN or (ahead & outside).any():
            continue
        point = np.array([*spot, top - 0.02])
        out.append(Grasp(_frame(np.array([0, 0, -1.0]), u, point), 0.012, "rim", KIND_SCORE["rim"]))
        lean = np.array([-u[1], u[0], 0.0])  # the hand leans square to the closing line, as a tilted top grasp
        for tilt in TILTS:
            for side in (1.0, -1.0):
                T = _frame(side * np.sin(tilt) * lean + np.array([0, 0, -np.cos(tilt)]), u, point)
                if hand_on_object(T, cloud) <= 3:
                    out.append(Grasp(T, 0.012, "tilted_rim", KIND_SCORE["tilted_rim"]))
    if outside.sum() >= RIM_SEEN:
        h = rel[outside]
        u = h.mean(0) / np.linalg.norm(h.mean(0))  # the handle's direction from the axis
        across = np.array([-u[1], u[0]])
        spot = centre + 0.5 * (radius + (h @ u).max()) * u
        width = 2 * np.abs((h - (spot - centre)) @ across).max()
        if width < MAX_OPENING - 2 * MIN_MARGIN:
            T = _frame(np.array([0, 0, -1.0]), np.r_[across, 0.0], np.array([*spot, top - 0.02]))
            out.append(Grasp(T, width, "handle", KIND_SCORE["handle"]))
    return out, float(r.max())


def ranked_grasps(cloud, scene_points, ik, q_seed, support_z=None):
    """Collision-free, reachable grasps in the order of their score, a candidate at a time: for each,
    the list of its hand turns that pass, [(grasp, q_pregrasp, q_grasp)] (empty where none does)."""
    n = 0
    for g in sorted(candidates(cloud, support_z), key=lambda g: -g.score):
        found = []
        for flip in (False, True):  # a parallel gripper is symmetric about its approach:
            T = g.T.copy()  # both hand turns are kept (the placement may reach only one)
            if flip:
                T[:3, :2] *= -1
            for back in PREGRASPS:  # near the edge of reach, a shorter pregrasp
                gg = Grasp(T, g.width, g.kind, g.score, back=back)
                boxes = gripper_boxes(gg.width, FINGER_CLEARANCE)
                gg.collisions = count_collisions(gg.T, gg.width, scene_points, boxes) + count_collisions(
                    gg.pregrasp(), gg.width, scene_points, boxes
                )
                if gg.collisions > 3:  # our choice: tolerate a few noisy points
                    continue
                pre = ik.solve_any(gg.pregrasp(), q_seed)
                at = ik.solve(gg.T, pre.q) if pre.ok else None
                if at is not None and at.ok:
                    gg.order, n = n, n + 1
                    found.append((gg, pre.q, at.q))
                    break
        yield found


def plan_grasps(cloud, scene_points, ik, q_seed, support_z=None, max_keep=8):
    """Collision-free, reachable grasps ranked by score, at least max_keep where there are as many:
    [(grasp, q_pregrasp, q_grasp)]."""
    ranked = []
    for found in ranked_grasps(cloud, scene_points, ik, q_seed, support_z):
        ranked += found
        if len(ranked) >= max_keep:
            break
    return ranked
