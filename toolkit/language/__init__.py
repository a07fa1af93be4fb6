"""Chapter 5, commands in words (ours, beyond the paper): objects named by what the robot
perceives, and commands parsed into planner goals.

names     a name per segment from its cloud (the category classifier) and its pixels (colour)
command   "put the red mug left of the box, then ..." -> steps of (query, [(goal, anchor), ...])
plans     the steps as planning problems, planned one after another on the imagined scene
"""

__all__ = [
    "Command",
    "CommandError",
    "Perceived",
    "Step",
    "name_segments",
    "parse",
    "perceive",
    "plan_steps",
    "problem_for",
    "steps_of",
    "world_colours",
]


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .command import Command, CommandError, Step, parse  # noqa: F401 (returned below)
    from .names import Perceived, name_segments, perceive, world_colours  # noqa: F401 (returned below)
    from .plans import plan_steps, problem_for, steps_of  # noqa: F401 (returned below)

    return locals()[name]
