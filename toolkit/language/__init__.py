"""Chapter 5, commands in words (ours, beyond the paper): objects named by what the robot
perceives, and commands parsed into planner goals.

names     a name per segment from its cloud (the category classifier) and its pixels (colour)
command   "put the red mug left of the box, then ..." -> steps of (query, [(goal, anchor), ...])
"""

from .command import Command, CommandError, Step, parse
from .names import Perceived, perceive

__all__ = ["Command", "CommandError", "Perceived", "Step", "parse", "perceive"]
