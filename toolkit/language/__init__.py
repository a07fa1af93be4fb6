"""Chapter 5, commands in words (ours, beyond the paper): objects named by what the robot
perceives, and commands parsed into planner goals.

names     a name per segment from its cloud (the category classifier) and its pixels (colour)
command   "put the red mug left of the box, then ..." -> steps of (query, [(goal, anchor), ...])
plans     the steps as planning problems, planned one after another on the imagined scene
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "command": ("Command", "CommandError", "Step", "parse"),
        "names": ("Perceived", "name_segments", "perceive", "with_own_name", "world_colours"),
        "plans": ("one_step", "plan_steps", "problem_for", "steps_of"),
    },
)
