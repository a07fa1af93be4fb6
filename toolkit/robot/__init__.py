"""Chapter 4, the robot: the Panda picks the query and places it where the planner said.

settings     MotionSettings: every choice of the chapter, one frozen dataclass passed in
hand         the Panda hand as boxes in the TCP frame, and the points they hold
grasp        antipodal grasps on the query's cloud (top, shifted, tilted, side); rims: rim and handle grasps
ik           whole-arm inverse kinematics with placo, on the URDF MuJoCo simulates
trajectory   jerk-limited joint trajectories with ruckig
clearance    every collision check: the hand, the arm's links and the carried object against the cloud
placements   the order the planner's placements are tried in by the arm
motion       the waypoints, the straight lines between them, the search for a grasp and a placement
controller   a motion run in MuJoCo: the actuators track it, the fingers close and open
pick_place   pick_and_place: the grasp and placement chosen, the motion run, the outcome measured
pipeline     plan for the arm, execute, measure: one task end to end
arrangement  steps carried out in turn, the scene sensed again before each

Poses are 4x4 matrices named in the monogram notation of Tedrake's Robotic Manipulation: X_AB is
frame B's pose in frame A, so X_AC = X_AB X_BC.  W is the world, G the gripper's TCP (hand.py says
its axes); the placement's M(delta) moves the object in W, so the TCP that sets it down is at
X_WGplace = M X_WG.
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "ik": ("IK",),
        "pick_place": ("Execution", "pick_and_place"),
        "settings": ("MOTION", "MotionSettings"),
        "pipeline": ("Outcome", "execute_plan", "outcome", "plan_for_arm", "run_task"),
    },
)
