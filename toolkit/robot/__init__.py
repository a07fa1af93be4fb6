"""Chapter 4, the robot: the Panda picks the query and places it where the planner said.

grasp        antipodal grasps on the query's cloud (top, tilted, side, rim and handle approaches)
ik           whole-arm inverse kinematics with placo, on the URDF MuJoCo simulates
trajectory   jerk-limited joint trajectories with ruckig
arm_check    the arm's links against the scene's points
placements   the order the planner's placements are tried in by the arm
execute      pick_and_place: waypoints, motion in MuJoCo, the measured outcome
pipeline     plan for the arm, execute, measure: one task end to end
"""

__all__ = ["IK", "Execution", "TaskOutcome", "execute_plan", "pick_and_place", "plan_for_arm", "run"]


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .execute import Execution, pick_and_place  # noqa: F401 (returned below)
    from .ik import IK  # noqa: F401 (returned below)
    from .pipeline import TaskOutcome, execute_plan, plan_for_arm, run  # noqa: F401 (returned below)

    return locals()[name]
