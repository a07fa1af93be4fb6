"""Antipodal grasps for the Panda's parallel gripper on a segmented object cloud.

Candidates come from top approaches (closing direction at `top_angles` angles in the horizontal
plane and square to the faces of the top face's tightest rectangle, pads at three depths below the
top), shifted top approaches (square to the faces, 2 or 4 cm off the top face's centre along the
face the pads press on: the hand then clears a tall neighbour beside it), tilted top approaches
(the same closing lines, the hand leaning 20 or 35 degrees to either side of them: the wrist then
clears a tall neighbour or reaches a far object), side approaches (horizontal or tilted, up to 90
degrees around the direction from the robot, and square to a face, backed off along the approach
where the hand would meet the object's near side) and, for open containers, rim grasps across the
wall on the circle fitted to the rim (upright or leaning) and one across a handle (rims.py).  The
others are centred on the top face's centre (a single view sees the top whole but not the far
faces).  Each is kept if the width across the fingers fits the opening, the fingers close square to
a box's faces, the object does not widen at the fingertips, the gripper's boxes hold no scene points
(nor, for a leaning or side approach, the object's own), and placo reaches both the pregrasp and
the grasp.  Ranked: top before tilted before side, then rim, leaning rim and handle; narrow grips,
pads near the centroid (in height: the middle of an object short enough for top grasps to reach
it, so a round object is squeezed at its widest; and, for a shifted grasp, across).  A grasp's
pose is X_WG, the TCP frame G in the world (hand.py says G's axes).
"""

from dataclasses import dataclass

import numpy as np

from . import hand as H
from .hand import DOWN, frame
from .rims import rim_grasps
from .settings import MOTION, MotionSettings


@dataclass
class Grasp:
    X_WG: np.ndarray  # (4, 4) the TCP's pose in the world frame
    width: float  # the width the open fingers straddle (m): the object's seen width, or more where there is room
    kind: str  # a key of MotionSettings.kind_score: "top", "shifted", "tilted", "side", "rim", "tilted_rim", "handle"
    score: float
    collisions: int = 0
    back: float = MOTION.pregrasp  # the pregrasp lies this far back along the approach
    order: int = -1  # its place among the grasps ranked_grasps found (0: the best), where it came from there

    def pregrasp(self) -> np.ndarray:
        """X_WG of the pregrasp: `back` behind the grasp along the approach (G's z)."""
        X = self.X_WG.copy()
        X[:3, 3] -= self.back * X[:3, 2]
        return X


def _horizontal(th):
    return np.array([np.cos(th), np.sin(th), 0.0])


def _backed_off(X_WG, cloud, s: MotionSettings):
    """A side grasp moved back along its approach until the hand's face is s.side_gap short of the
    object's near side (the pads then hold the object nearer that side); None where that takes the
    TCP more than s.side_back from the centre."""
    local = H.in_hand(X_WG, cloud)
    lo, hi = np.array(H.HAND_BOX)
    ahead = local[np.all((local[:, :2] >= lo[:2]) & (local[:, :2] <= hi[:2]), axis=1), 2]
    if len(ahead) == 0:
        return X_WG
    near = np.sort(ahead)[min(s.noise_points, len(ahead) - 1)]  # the near side, past the sensor's few outliers
    back = hi[2] + s.side_gap - near
    if back <= 0:
        return X_WG
    if back > s.side_back:
        return None
    X = X_WG.copy()
    X[:3, 3] -= back * X[:3, 2]
    return X


def _half(y):
    """The farther side's distance from the closing line's centre, ignoring the two farthest
    points (the sensor's outliers) but not the few points a thin rim leaves."""
    a = np.sort(np.abs(y))
    return float(a[-min(3, len(a))])


def _width(cloud, X_WG, s: MotionSettings):
    """Width the open fingers must straddle, centred on the TCP (points across the closing line,
    from the hand's side down to the fingertips), and whether the grip is sound: the object does
    not widen at the fingertips (a shoulder there would take the squeeze on a slope).  A single view
    misses the far faces, so the width is twice the farther visible side (objects are near symmetric
    about their top face's centre)."""
    local = H.in_hand(X_WG, cloud)
    near = np.abs(local[:, 0]) < s.width_band
    band = local[near & (local[:, 2] > -s.width_reach) & (local[:, 2] < H.FINGER_PAD[1])]
    if len(band) < s.width_points:
        return None, False
    w = 2 * _half(band[:, 1])
    above = band[band[:, 2] < H.FINGER_PAD[1] - s.fingertip, 1]
    sound = len(above) < s.taper_points or w - 2 * _half(above) < s.max_taper
    return w, sound


def _top_poses(c, top, bottom, face, s: MotionSettings):
    """Top approaches at every depth and closing angle, then the shifted ones (square to the faces)."""
    height = top - bottom
    out = []
    for depth in s.top_depths:
        z = max(top - depth, bottom + 0.5 * height, bottom + H.FINGER_TIP + s.tip_above_support)
        for th in [np.pi * k / s.top_angles for k in range(s.top_angles)] + [face, face + np.pi / 2]:
            out.append(("top", frame(DOWN, _horizontal(th), np.array([c[0], c[1], z]))))
    return out


def _shifted_poses(c, lid, shallow, face, s: MotionSettings):
    """Top approaches off the top face's centre, square to the faces, where the fingers stay on it."""
    out = []
    for th in (face, face + np.pi / 2):
        closing = _horizontal(th)
        along = np.array([-closing[1], closing[0]])  # the hand's x: along the face the pads press on
        u = (lid[:, :2] - c[:2]) @ along
        for shift in [x for d in s.top_shifts for x in (d, -d)]:
            if np.percentile(u, 3) + s.shift_edge <= shift <= np.percentile(u, 97) - s.shift_edge:
                centre = np.array([*(c[:2] + shift * along), shallow])
                out.append(("shifted", frame(DOWN, closing, centre)))
    return out


def _tilted_poses(c, shallow, face, s: MotionSettings):
    """Top approaches leaning by each of s.tilts to either side, square to the closing line."""
    out = []
    for th in [face, face + np.pi / 2] + [np.pi * k / s.tilt_closings for k in range(s.tilt_closings)]:
        closing = _horizontal(th)
        lean = np.array([-closing[1], closing[0], 0.0])  # square to the closing line, in the horizontal plane
        for tilt in s.tilts:
            for side in (1.0, -1.0):
                approach = side * np.sin(tilt) * lean + np.array([0, 0, -np.cos(tilt)])
                out.append(("tilted", frame(approach, closing, np.array([c[0], c[1], shallow]))))
    return out


def _side_poses(cloud, c, top, bottom, face, s: MotionSettings):
    """Side approaches around the direction from the robot and square to the faces it sees, each
    horizontal and leaning down, backed off where the hand would meet the object's near side."""
    radial = np.array([c[0], c[1], 0.0])
    radial /= max(np.linalg.norm(radial), 1e-9)
    bearing = np.arctan2(radial[1], radial[0])
    facing = [
        a
        for a in (face + k * np.pi / 2 for k in range(4))  # square to a face, from the robot's side
        if np.cos(a - bearing) > np.cos(np.deg2rad(s.side_angles[-1]))
    ]
    z = max(bottom + 0.5 * (top - bottom), bottom + s.side_low)
    if top < z:  # the pads would pass over the object (a marker lying flat): top grasps only
        return []
    out = []
    for a in list(np.deg2rad(s.side_angles)) + [a - bearing for a in facing]:
        r = np.array([np.cos(a) * radial[0] - np.sin(a) * radial[1], np.sin(a) * radial[0] + np.cos(a) * radial[1], 0])
        for tilt in (0.0, s.side_tilt):  # horizontal and slightly downward
            approach = r * np.cos(tilt) + np.array([0, 0, -np.sin(tilt)])
            X = _backed_off(frame(approach, np.cross([0, 0, 1.0], r), np.array([c[0], c[1], z])), cloud, s)
            if X is not None:
                out.append(("side", X))
    return out


def candidates(cloud, support_z=None, s: MotionSettings = MOTION) -> list:
    """Top, shifted, tilted, side and rim grasp candidates for an object cloud (N, 3) (the module's docstring)."""
    top = np.percentile(cloud[:, 2], 98)
    # the centre of the top face (seen whole from above), not the cloud's mean, which a single
    # view biases toward the faces it sees
    lid = cloud[cloud[:, 2] > top - s.top_band]
    c = np.array([*(np.percentile(lid[:, :2], 97, 0) + np.percentile(lid[:, :2], 3, 0)) / 2, cloud[:, 2].mean()])
    rims, ring_r = rim_grasps(cloud, top, s)
    gap = np.linalg.norm(lid[:, :2] - c[:2], axis=1)
    if ring_r == 0 and gap.min() > s.off_object:  # a curved object (a banana; not an open container) is
        c[:2] = lid[np.argmin(gap), :2]  # not there at its top face's middle: its nearest top point instead
    bottom = support_z if support_z is not None else cloud[:, 2].min()
    # the pads' height is scored against the middle of the object's height where top grasps reach it,
    # not the cloud's mean (which the view lifts toward the top): a round object is squeezed at its
    # widest, not above it; a taller object keeps the cloud's mean (its top grasps stay first)
    middle = (top + bottom) / 2 if top - (top + bottom) / 2 <= s.top_depths[-1] else c[2]
    # a box fits the opening only when the fingers close square to its faces (a 7 cm carton turned by
    # 7.5 degrees spans 7.9 cm), so the faces' directions, from the top face's tightest rectangle, join
    # the fixed angles
    face = _face_angle(lid[:, :2])
    boxy = _rectangle_area(lid[:, :2], face + np.pi / 4) > s.boxy * _rectangle_area(lid[:, :2], face)
    shallow = max(top - s.top_depths[0], bottom + 0.5 * (top - bottom))  # the shifted and tilted grasps' pads
    poses = (
        _top_poses(c, top, bottom, face, s)
        + _shifted_poses(c, lid, shallow, face, s)
        + _tilted_poses(c, shallow, face, s)
        + _side_poses(cloud, c, top, bottom, face, s)
    )
    grasps = [Grasp(X, w, kind, s.kind_score[kind]) for kind, X, w in rims]
    for kind, X in poses:
        if not _square_to_faces(X, face, boxy, s):  # across a box's faces at a slant, a pad meets an edge
            continue
        w, sound = _width(cloud, X, s)
        if w is not None and ring_r > 0:
            w = max(w, 2 * ring_r)  # a container is straddled across its whole rim
        if w is None or not sound or not (s.min_width < w < H.MAX_OPENING - 2 * s.min_margin):
            continue
        if kind in ("tilted", "side") and H.hand_on_object(X, cloud) > s.noise_points:  # the hand would push it
            continue
        # prefer top grasps, then tilted ones, narrow grips, and pads at mid-height and near the centre (less torque)
        score = (
            s.kind_score[kind]
            - s.width_cost * w
            - s.height_cost * abs(X[2, 3] - middle)
            - s.shift_cost * np.linalg.norm(X[:2, 3] - c[:2])
        )
        grasps.append(Grasp(X, w, kind, score))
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


def _square_to_faces(X_WG, face, boxy, s: MotionSettings):
    """Whether the closing line (G's y) is square to a box's faces (within s.square_tol); always where
    the top face is not a box's."""
    off = (np.arctan2(X_WG[1, 1], X_WG[0, 1]) - face) % (np.pi / 2)
    return not boxy or min(off, np.pi / 2 - off) <= s.square_tol


def _reached(g: Grasp, scene_points, ik, q_seed, s: MotionSettings):
    """(grasp, q_pregrasp, q_grasp) for g with the first pregrasp distance that clears the scene
    (the fingers s.finger_clearance wider) and that placo reaches, pregrasp and grasp; else None.
    The grasp straddles the widest of g.width + s.extra_opening that clears."""
    for back in s.pregrasps:  # near the edge of reach, a shorter pregrasp
        gg = _widest_clear(g, back, scene_points, s)
        if gg is None:
            continue
        pre = ik.solve_any(gg.pregrasp(), q_seed)
        at = ik.solve(gg.X_WG, pre.q) if pre.ok else None
        if at is not None and at.ok:
            return gg, pre.q, at.q
    return None


def _widest_clear(g: Grasp, back: float, scene_points, s: MotionSettings):
    """g with its pregrasp `back` and the widest width of g.width + s.extra_opening whose fingers
    clear the scene at the grasp and the pregrasp (a one-sided view shows a round object narrower
    than it is: the fingers then open wider where there is room); None where none does."""
    for extra in sorted(s.extra_opening, reverse=True):
        gg = Grasp(g.X_WG, g.width + extra, g.kind, g.score, back=back)
        boxes = H.gripper_boxes(gg.width, s.finger_clearance, s)
        gg.collisions = H.count_collisions(gg.X_WG, gg.width, scene_points, boxes) + H.count_collisions(
            gg.pregrasp(), gg.width, scene_points, boxes
        )
        if gg.collisions <= s.noise_points:
            return gg
    return None


def ranked_grasps(cloud, scene_points, ik, q_seed, support_z=None, s: MotionSettings = MOTION):
    """Collision-free, reachable grasps in the order of their score, a candidate at a time: for each,
    the list of its hand turns that pass, [(grasp, q_pregrasp, q_grasp)] (empty where none does)."""
    n = 0
    for g in sorted(candidates(cloud, support_z, s), key=lambda g: -g.score):
        found = []
        for flip in (False, True):  # a parallel gripper is symmetric about its approach:
            X = g.X_WG.copy()  # both hand turns are kept (the placement may reach only one)
            if flip:
                X[:3, :2] *= -1
            hit = _reached(Grasp(X, g.width, g.kind, g.score), scene_points, ik, q_seed, s)
            if hit is not None:
                hit[0].order, n = n, n + 1
                found.append(hit)
        yield found


def plan_grasps(cloud, scene_points, ik, q_seed, support_z=None, max_keep=8, s: MotionSettings = MOTION) -> list:
    """Collision-free, reachable grasps ranked by score, at least max_keep where there are as many:
    [(grasp, q_pregrasp, q_grasp)]."""
    ranked = []
    for found in ranked_grasps(cloud, scene_points, ik, q_seed, support_z, s):
        ranked += found
        if len(ranked) >= max_keep:
            break
    return ranked


SURFACE_POINTS = 2000  # our choice: points sampled over an object's whole surface to ask whether it offers a grasp


def offers_grasp(mesh, s: MotionSettings = MOTION) -> str | None:
    """None where the object (a trimesh, its base at z = 0) offers the hand a grasp: candidates() on
    points over its whole surface, standing as it stands; else why not, in its sizes.  The fingers
    close across it horizontally (top, tilted and side grasps) and open to MAX_OPENING."""
    from ..world.objects import narrowest_width

    points = np.asarray(mesh.sample(SURFACE_POINTS, seed=0), float)
    with np.errstate(invalid="ignore", divide="ignore"):
        if candidates(points, support_z=0.0, s=s):
            return None
    narrowest, height = narrowest_width(mesh.vertices), float(mesh.extents[2])
    widest = H.MAX_OPENING - 2 * s.min_margin
    return (
        f"it is {100 * narrowest:.1f} cm wide at its narrowest ({100 * height:.1f} cm tall): the Panda's fingers close"
        f" across an object horizontally and take it up to {100 * widest:.1f} cm across (they open to"
        f" {100 * H.MAX_OPENING:.0f} cm, {1000 * s.min_margin:.0f} mm a side left clear), so no grasp fits it"
    )
