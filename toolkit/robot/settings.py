"""The robot's choices: one frozen dataclass that pick and place, the grasps and the clearance
checks read, as `planning.PlannerSettings` is the planner's.

    pick_and_place(world, problem, plan, ik)                                   # MOTION, the defaults
    pick_and_place(world, problem, plan, ik, dataclasses.replace(MOTION, tilts=()))   # the hand kept upright

The Panda's own measures (the hand's boxes, its finger travel, the ready pose) are facts, not
choices: they sit in `hand.py` and `world/panda.py`.  Every value here is our choice unless its
comment names the paper.
"""

from dataclasses import dataclass, field

import numpy as np

from .. import config as C


def _kind_score():  # the ranking's base by grasp kind
    return {"top": 1.0, "shifted": 1.0, "tilted": 0.95, "side": 0.9, "rim": 0.6, "tilted_rim": 0.58, "handle": 0.55}


@dataclass(frozen=True)
class MotionSettings:
    # ---------------------------------------------------------------- the fingers
    width_margin: float = 0.007  # clearance left on each side of the object as the fingers open ...
    min_margin: float = 0.004  # ... or at least this much when the object nearly fills the opening
    finger_speed: float = 0.05  # finger speed limit (m/s), as the Franka Hand's
    close_time: float = 1.5  # seconds to close (fingers move at finger_speed, then the force builds)
    grip_per_litre: float = 20.0  # each finger squeezes 20 N a litre of the object's hull (a full litre bottle,
    # ~1 kg, held by two fingers at friction 1 with a 4x margin for the carry and an off-centre grip) ...
    grip_min: float = 5.0  # ... and at least 5 N (a 13 g paper cup; 10 N of friction against 0.1 N of weight)
    release_hold: float = 0.8  # seconds the fingers take to open at the release pose
    finger_clearance: float = 0.004  # at the grasp and its pregrasp the fingers keep 4 mm from the scene's
    # points across the approach (a neighbour's edge shows only a few points: the noise allowance alone
    # would let a fingertip come down on it)
    noise_points: int = 3  # a box of the hand or an arm link may hold this many scene points (sensor noise)
    width_band: float = 0.02  # a grasp's width is measured on the points within 2 cm of the closing line ...
    width_reach: float = 0.10  # ... from 10 cm above the TCP (the hand's side) down to the fingertips ...
    width_points: int = 5  # ... of which it needs at least 5 (fewer: no grasp there)
    # ---------------------------------------------------------------- grasp candidates (grasp.py)
    pregrasp: float = 0.10  # the pregrasp 10 cm back along the approach (and the retreat after release) ...
    pregrasp_short: float = 0.05  # ... or 5 cm where 10 cm is out of reach (a top grasp near the edge of reach)
    top_band: float = 0.015  # the top face: the cloud's points within 1.5 cm of its top ...
    off_object: float = 0.01  # ... whose middle is on the object unless no point of it lies within 1 cm
    top_depths: tuple = (0.015, 0.03, 0.045)  # pad centre this far below the top for top grasps ...
    tip_above_support: float = 0.006  # ... but the fingertips this far above its support (else its lowest seen point)
    # (a marker lying flat, 1.8 cm thick, is taken by its upper part and the fingers clear the counter)
    top_angles: int = 12  # top grasps close at 12 angles in the horizontal plane (and square to the faces)
    top_shifts: tuple = (0.02, 0.04)  # shifted top grasps this far off the top face's centre, either way, along
    # the hand's narrow side (x), where the fingers stay on the face: the hand then clears a tall neighbour
    shift_edge: float = 0.02  # ... the shifted pad's centre stays this far inside the top face's end
    shift_cost: float = 3.0  # ... and its score drops by this much a metre of shift (the grip takes more torque)
    tilts: tuple = (0.35, 0.6)  # tilted top approaches lean 20 and 35 degrees off vertical ...
    tilt_closings: int = 4  # ... with the closing line square to the top face's sides or at 4 fixed angles
    side_angles: tuple = (-90, -67, -45, -20, 0, 20, 45, 67, 90)  # side approaches (deg) around the robot's direction
    side_tilt: float = 0.35  # side approaches also lean 20 degrees down
    side_low: float = 0.03  # a side grasp's pads at least 3 cm above the support
    side_gap: float = 0.003  # a side grasp's hand stops this far short of the object's near side, ...
    side_back: float = 0.03  # ... its TCP backed off the centre along the approach by at most this much
    max_taper: float = 0.004  # the object may widen by 4 mm at the fingertips ...
    fingertip: float = 0.008  # ... over their last 8 mm ...
    taper_points: int = 3  # ... seen there by 3 points or more
    boxy: float = 1.5  # a top face is a box's when its bounding rectangle turned 45 degrees off its tightest one
    # is 1.5 times as large (seen: the cookie and macaroni boxes 1.7-1.8, round tops 1.0-1.4) ...
    square_tol: float = float(np.deg2rad(10))  # ... and the fingers then close within 10 degrees of square to its faces
    extra_opening: tuple = (0.012, 0.006, 0.0)  # the fingers straddle the seen width and this much more, the widest
    # that clears the scene: seen from one side, a round object is narrower than it is (a paper cup's 5.7 cm rim
    # seen as 4.1 cm, a pear's 6.7 cm as 4.6), and fingers opened for the seen width land on it
    min_width: float = 0.005  # a grasp spans at least 5 mm
    width_cost: float = 2.0  # the score drops by 2 a metre of width (narrow grips first) ...
    height_cost: float = 3.0  # ... and by 3 a metre of the pads' height off the centroid's (less torque)
    # ---------------------------------------------------------------- rims and handles (grasp.py)
    rim_band: float = 0.012  # the rim: the cloud's points within 1.2 cm of its top
    rim_depth: float = 0.02  # rim and handle grasps close 2 cm below the top
    rim_width: float = 0.012  # the width a rim grasp straddles (the wall's, with room)
    rim_fit_tol: float = 0.01  # rim points more than 1 cm off the fitted circle (a handle) are left out of the fit
    rim_angles: int = 16  # rim grasps at 16 angles around the rim
    rim_wall: float = 0.005  # a rim is a thin wall: half its points (a handle's aside) within 5 mm of the fitted
    # circle (seen: the YCB mug and bowl 2.3-3.3 mm, a red mug seen far off by 27 points 4.2, a banana's arc 5.8-7.1)
    rim_spot: float = 0.01  # a rim grasp needs the wall seen within 1 cm of its spot on the circle ...
    rim_seen: int = 3  # ... by at least 3 points
    handle_clear: float = 0.015  # the outer finger (22 mm wide) of a rim grasp passes 4 mm clear of a handle
    kind_score: dict = field(default_factory=_kind_score)
    # ---------------------------------------------------------------- the motion (motion.py)
    lift: float = 0.10  # lift at least 10 cm after grasping ...
    lift_min: float = 0.05  # ... or 5 cm far from the base, where the arm cannot lift 10 cm straight up
    carry_clearance: float = 0.05  # carry the object 5 cm above the highest point in view
    top_percentile: float = 99.9  # the highest point in view: this percentile of the scene's heights
    carry_margin: float = 0.005  # the carried object keeps 5 mm from the scene's points (noise_points allowed) ...
    above_support: float = 0.02  # ... counting those more than 2 cm above its support (also on the way in)
    standoff: float = 0.10  # a standoff 10 cm above the planned placement
    release: float = C.RELEASE  # paper: release 2 cm above the placement
    height_step: float = 0.05  # where the carry height is out of reach, try 5 cm lower each time
    line_step: float = 0.025  # straight-line moves are IK-solved every 2.5 cm
    home_samples: int = 20  # the joint-space moves from and to home are checked at 20 configurations
    hand_step: float = 0.01  # on a joint-space move the hand is checked every 0.01 rad (1 cm at 1 m)
    entry_above: float = 0.15  # where the move from home to a pregrasp meets the scene, go by way of the TCP
    # 15 cm above the highest point in view, over the pregrasp
    grasps_tried: int = 8  # the motion is sought with the 8 best grasps whose way in clears the arm ...
    grasps_planned: tuple = (8, 32)  # ... found among the 8 best grasps, or the 32 best where none of those
    arm_margin: float = 0.01  # scene points within 1 cm of an arm link count as a hit
    # ---------------------------------------------------------------- the outcome (pick_place.py)
    lifted_fraction: float = 0.5  # grasped: the object rose by at least half the planned lift ...
    lift_follow: float = 0.03  # ... moving as the hand did, within 3 cm

    @property
    def pregrasps(self) -> tuple:
        return (self.pregrasp, self.pregrasp_short)


MOTION = MotionSettings()
