"""A parsed command turned into plans.

    plans = plan_steps(points, labels, camera, command, preset, seed)

Each step is a planning problem over all its terms (planning.Problem with `more`).  Without the
robot, the steps are planned one after another on the imagined scene: after a step, its query's
points are moved by the planned motion, Z' = T(Z, x_i (+) delta) (Eq. 2), and the next step sees
that scene.  With the robot, `robot.arrangement.run_sequence` carries the steps out and senses
the scene again between them.
"""

import numpy as np

from .. import config as C
from ..planning import Preset, Problem, find_placement
from ..world.seeds import step_seed
from ..world.transform import motion, transform_scene
from .command import Command, Step

ARM = {"reach": C.REACH, "check_support": True}  # a problem as the arm poses it (robot.arrangement)


def problem_for(points, labels, camera, step: Step, **kw) -> Problem:
    """The planning problem of one step: its query and its (goal, anchor) terms."""
    return Problem(points, labels, step.query, step.terms, camera, **kw)


def one_step(query: int, anchor: int, goal: tuple) -> Command:
    """A goal as a command of one step: put the query `goal` the anchor."""
    text = f"put {query} {' and '.join(goal)} {anchor}"
    return Command(text, [Step(query, [(tuple(goal), anchor)], text)])


def steps_of(command: Command) -> list:
    """The steps as robot.arrangement takes them: [(query, [(goal, anchor), ...]), ...]."""
    return [(s.query, s.terms) for s in command.steps]


def plan_steps(
    points, labels, camera, command: Command, preset: Preset, seed: int = 0, on_iteration=None, arm: bool = False
) -> list:
    """[(problem, result)] per step, each planned on the scene the steps before it leave (imagined);
    stops after a step that finds no placement.  on_iteration(step, k, iteration), if given, sees
    each CEM iteration of each step as it ends (find_placement's on_iteration, with the step's index).
    arm: each step posed as the arm poses it (within REACH, held up by what the camera saw), so the
    first step's plan is the one robot.arrangement.run_sequence would make on the same view."""
    out = []
    for k, step in enumerate(command.steps):
        problem = problem_for(points, labels, camera, step, **(ARM if arm else {}))
        seen = None if on_iteration is None else (lambda i, it, k=k: on_iteration(k, i, it))
        result = find_placement(problem, preset, seed=step_seed(seed, k), on_iteration=seen)
        out.append((problem, result))
        if not result.found:
            break
        cloud = np.asarray(points)[np.asarray(labels) == step.query]
        M = motion(result.delta, result.query_centroid, result.o_j)
        points, labels = transform_scene(points, labels, step.query, cloud @ M[:3, :3].T + M[:3, 3])
    return out
