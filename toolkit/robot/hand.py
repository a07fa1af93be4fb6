"""The Panda hand as the checks see it: boxes in the TCP frame G, and the points they hold.

The TCP frame G (the monogram names of robot/__init__.py): z = approach, y = closing direction
(the fingers slide along the hand's y), x = y cross z.  The boxes' bounds come from the URDF's
collision meshes; the fingers are opened for the object they straddle (`opening`).
"""

import numpy as np

from .settings import MOTION, MotionSettings

MAX_OPENING = 0.08  # the Panda hand: 2 x 4 cm finger travel
OPEN = MAX_OPENING / 2  # each finger's travel, fully open
DOWN = np.array([0, 0, -1.0])  # straight down: a top grasp's approach
FINGER_PAD = (-0.009, 0.0095)  # the finger pad along the approach axis, in G (from the URDF's boxes)
FINGER_BACK = -0.045  # where the fingers meet the hand, in G
FINGER_LENGTH = 0.02  # a finger's box reaches 2 cm out from the closing line's end ...
FINGER_TIP = 0.01  # ... and 1 cm past the TCP along the approach
PAD_HALF = 0.011  # the finger pad's half width, across the closing line (the URDF's finger box)
HAND_BOX = ((-0.032, -0.104, -0.129), (0.032, 0.104, -0.037))  # the hand's collision mesh, bounds in G
WRIST_BOX = ((-0.044, -0.054, -0.158), (0.044, 0.088, -0.104))  # link7's (fixed to the hand), bounds in G
HAND_REACH = 0.21  # every box lies within 21 cm of the TCP


def frame(approach, closing, center) -> np.ndarray:
    """X_WG with G's z along `approach`, its y along `closing` (made square to z), its origin at `center`."""
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    X = np.eye(4)
    X[:3, :3] = np.stack([np.cross(y, z), y, z], 1)
    X[:3, 3] = center
    return X


def opening(width: float, s: MotionSettings = MOTION) -> float:
    """Each finger's travel for a grasp of this width, as the gripper is opened for it: the object's
    half width and s.width_margin, or fully open where that does not fit."""
    return min(width / 2 + s.width_margin, OPEN)


def gripper_boxes(width: float, clearance: float = 0.0, s: MotionSettings = MOTION) -> list:
    """Boxes (lo, hi) in G: the two fingers (grown by `clearance` across the approach), the hand and
    the wrist (link7), the fingers opened for an object of this width (`opening`)."""
    half = opening(width, s)
    grow = np.array([clearance, clearance, 0.0])
    reach = half + FINGER_LENGTH
    return [
        (np.array([-PAD_HALF, half, FINGER_BACK]) - grow, np.array([PAD_HALF, reach, FINGER_TIP]) + grow),
        (np.array([-PAD_HALF, -reach, FINGER_BACK]) - grow, np.array([PAD_HALF, -half, FINGER_TIP]) + grow),
        *hand_boxes(),
    ]


def hand_boxes() -> list:
    """The hand's and the wrist's boxes (lo, hi) in G, without the fingers."""
    return [(np.array(lo), np.array(hi)) for lo, hi in (HAND_BOX, WRIST_BOX)]


def in_hand(X_WG: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World points p_W expressed in the TCP frame: p_G = X_WG^-1 p_W."""
    return (points - X_WG[:3, 3]) @ X_WG[:3, :3]


def _inside(local: np.ndarray, lo, hi) -> np.ndarray:
    """Which points (in G) lie inside the box (lo, hi), its faces included: one axis at a time."""
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    return (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]) & (z >= lo[2]) & (z <= hi[2])


def count_collisions(X_WG, width, points, boxes=None, s: MotionSettings = MOTION) -> int:
    """How many points lie inside the gripper's boxes at X_WG (all of `gripper_boxes`, or those given).
    The points outside the box around every box (most of a scene) are set aside first."""
    local = in_hand(X_WG, points)
    boxes = gripper_boxes(width, s=s) if boxes is None else boxes
    near = local[_inside(local, np.min([lo for lo, _ in boxes], 0), np.max([hi for _, hi in boxes], 0))]
    return int(sum(_inside(near, lo, hi).sum() for lo, hi in boxes))


def hand_on_object(X_WG, cloud) -> int:
    """How many of the object's own points the hand and wrist boxes hold (the fingers straddle it)."""
    return count_collisions(X_WG, 0.0, cloud, hand_boxes())
