"""The whole pipeline on one task: sense -> plan -> grasp -> move -> place -> measure.

    problem, plan = plan_for_arm(task, preset, seed)      # Algorithm 1, within reach, held up
    outcome = execute_plan(task, problem, plan, ik)       # the Panda picks and places in MuJoCo
    outcome = run(task, preset, ik, seed)                 # both

Used by `python -m toolkit demo`, lesson 11 and Table 3.  The viewer draws the stages from what
these return; nothing here draws.
"""

import time
from dataclasses import dataclass

from .. import config as C
from ..planning import Preset, Problem, find_placement
from ..planning.planner import PlanResult
from ..planning.settings import PlannerSettings
from ..world.tasks import Task
from .execute import Execution, pick_and_place


@dataclass
class TaskOutcome:
    planned: bool
    grasped: bool
    placed: bool
    reason: str
    seconds: float
    plan: PlanResult | None = None
    execution: Execution | None = None


def plan_for_arm(task: Task, preset: Preset, seed: int = 0, settings: PlannerSettings | None = None) -> tuple:
    """The planning problem for the arm (placements within REACH, held up by what the camera saw)
    and the planner's result on it."""
    problem = Problem.of(task, reach=C.REACH, check_support=True)
    return problem, find_placement(problem, preset, seed=seed, settings=settings)


def execute_plan(task: Task, problem: Problem, plan: PlanResult, ik, seconds: float = 0.0) -> TaskOutcome:
    """Pick and place as planned, measured; seconds: time already spent (planning)."""
    t0 = time.perf_counter()
    if not plan.found:
        return TaskOutcome(False, False, False, f"planner: {plan.reason}", seconds, plan)
    ex = pick_and_place(task.world, problem, plan, ik)
    ok = ex.planned
    return TaskOutcome(
        ok,
        ex.grasped,
        ex.placed,
        ex.reason if ok else f"motion: {ex.reason}",
        seconds + time.perf_counter() - t0,
        plan,
        ex,
    )


def run(task: Task, preset: Preset, ik, seed: int = 0, settings: PlannerSettings | None = None) -> TaskOutcome:
    """Plan and execute task.goal for task.query relative to task.anchor."""
    t0 = time.perf_counter()
    problem, plan = plan_for_arm(task, preset, seed, settings)
    return execute_plan(task, problem, plan, ik, time.perf_counter() - t0)
