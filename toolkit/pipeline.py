"""The whole pipeline on one kitchen scene: sense -> plan -> grasp -> move -> place -> measure.

Used by `python -m toolkit demo`, lesson 11 and Table 3.
"""
import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from . import config as C
from . import parts
from .planner import find_placement


@dataclass
class Outcome:
    planned: bool
    grasped: bool
    placed: bool
    reason: str
    seconds: float
    plan: object = None
    execution: object = None


def run(scene, rel, disc, ik, viewer=None, preset="full_lf100", seed=0, budget=C.TIME_BUDGET):
    """Plan and execute scene.goal for scene.query relative to scene.anchor; show each stage if a viewer is
    given. budget: the planner's, in seconds (None: by draws only, as the evaluations plan)."""
    from .execute import pick_and_place
    from .plan_cli import show_plan
    t0 = time.perf_counter()
    problem = scene.problem
    world = scene.world
    if viewer is not None:
        keep = problem.points[:, 2] > -0.3
        viewer.step(f"sensed: segmented cloud; goal {', '.join(problem.goal)}(query {problem.query}, anchor {problem.anchor})")
        viewer.cloud("pipeline/cloud", problem.points[keep], problem.labels[keep], 0.005)
    # the arm must reach the placement, and what the camera saw must hold the object up there
    problem = dataclasses.replace(problem, reach=C.REACH, support=True)
    result = find_placement(problem, parts.preset(preset, rel, disc), seed=seed, budget=budget)
    if viewer is not None:
        show_plan(viewer, problem, result, name="pipeline/plan")
    if not result.found:
        return Outcome(False, False, False, f"planner: {result.reason}", time.perf_counter() - t0, result)
    ex = pick_and_place(world, problem, result, ik)
    if viewer is not None and ex.frames:
        fallback = "" if ex.rank == 0 and not ex.turn else \
            f"; the best placement was out of reach or blocked for the hand or arm, the planner's #{ex.rank + 1} used" + (
                f", turned {np.degrees(ex.turn):+.0f} degrees" if ex.turn else "")
        viewer.step(f"pick and place ({ex.grasp.kind} grasp): {ex.reason}{fallback}")
        viewer.animate_world(world, ex.frames)
    ok = ex.planned
    return Outcome(ok, ex.grasped, ex.placed, ex.reason if ok else f"motion: {ex.reason}", time.perf_counter() - t0,
                   result, ex)
