"""The whole pipeline on one task: sense -> plan -> grasp -> move -> place -> measure.

    problem, plan = plan_for_arm(task, preset, seed)      # Algorithm 1, within reach, held up
    outcome = execute_plan(task, problem, plan, ik)       # the Panda picks and places in MuJoCo
    outcome = run_task(task, preset, ik, seed, on_plan=draw)   # both, planning again where the arm has nothing to do

Where a plan gives the arm nothing it can execute (the planner found no feasible sample, or the arm
reaches none of its placements with any grasp), `plan_and_pick` plans again with fresh draws, at
most REPLANS times, and shows each plan to `on_plan` (a viewer's drawing) before the arm tries
it.  The world is untouched until a motion runs, so every try sees the same scene.  Where no grasp
is found, planning again cannot help (the grasps do not depend on the plan).

Used by `python -m toolkit demo`, lesson 11, Table 3 and the arrangements in sequence.  The viewer
draws the stages from what these return and show; nothing here draws.
"""

import time
from dataclasses import dataclass, field

from .. import config as C
from ..planning import Preset, Problem, find_placement
from ..planning.problem import PlanResult
from ..planning.settings import PlannerSettings
from ..world import seeds
from ..world.tasks import Task
from .pick_place import Execution, pick_and_place
from .settings import MOTION, MotionSettings

REPLANS = 2  # our choice: plan again at most twice where a plan gives the arm nothing to execute


@dataclass
class Outcome:
    """What came of a plan and its execution: a task's (run_task) or a step's of a sequence (robot.arrangement)."""

    planned: bool  # a placement was found and the arm could reach it
    grasped: bool
    placed: bool  # its terms hold after settling and the object ended near its planned pose
    reason: str
    seconds: float = 0.0  # planning and execution, where timed
    plan: PlanResult | None = None
    execution: Execution | None = None
    plans: int = 1  # how many plans were made (1 + the times it planned again)
    query: int = 0  # the object moved ...
    terms: list = field(default_factory=list)  # ... and its [(goal, anchor), ...]
    problem: object = None  # the planning problem, on what the camera saw before it


def arm_problem(task: Task) -> Problem:
    """The planning problem for the arm: placements within REACH, held up by what the camera saw."""
    return Problem.of(task, reach=C.REACH, check_support=True)


def plan_for_arm(task: Task, preset: Preset, seed: int = 0, settings: PlannerSettings | None = None) -> tuple:
    """The planning problem for the arm (arm_problem) and the planner's result on it."""
    problem = arm_problem(task)
    return problem, find_placement(problem, preset, seed=seed, settings=settings)


def execute_plan(
    task: Task, problem: Problem, plan: PlanResult, ik, seconds: float = 0.0, motion: MotionSettings = MOTION
) -> Outcome:
    """Pick and place as planned, measured; seconds: time already spent (planning)."""
    t0 = time.perf_counter()
    ex = pick_and_place(task.world, problem, plan, ik, s=motion) if plan.found else None
    return outcome(plan, ex, seconds + time.perf_counter() - t0)


def nothing_to_execute(plan: PlanResult, ex: Execution | None) -> bool:
    """The plan gave the arm nothing it can execute: no feasible sample, or grasps but no placement
    the arm reaches with one of them. A fresh plan may do better in both cases."""
    return not plan.found or (ex is not None and ex.no_placement)


def plan_and_pick(
    world,
    problem: Problem,
    preset: Preset,
    ik,
    seed: int = 0,
    settings=None,
    replans: int = REPLANS,
    on_plan=None,
    motion: MotionSettings = MOTION,
    on_frame=None,
    first: PlanResult | None = None,
):
    """Plan, then pick and place; where the plan gives the arm nothing to execute, plan again with
    seeds.replan_seed(seed, k) (k = 1 .. replans). on_plan(problem, plan, k), if given, sees each plan
    before the arm tries it (a viewer draws it); on_frame goes to pick_and_place; first: the plan
    with `seed` already made, used as the first.  Returns (the last plan, its execution or None
    where the planner found nothing, how many plans were made)."""
    for k in range(replans + 1):
        made = first if k == 0 and first is not None else None
        plan = made or find_placement(problem, preset, seed=seeds.replan_seed(seed, k), settings=settings)
        if on_plan is not None:
            on_plan(problem, plan, k)
        ex = pick_and_place(world, problem, plan, ik, s=motion, on_frame=on_frame) if plan.found else None
        if not nothing_to_execute(plan, ex):
            break
    return plan, ex, k + 1


def outcome(plan: PlanResult, ex: Execution | None, seconds: float = 0.0, plans: int = 1, **of) -> Outcome:
    """The Outcome of a plan and its execution (None: the planner found nothing); of: its query,
    terms and problem."""
    if ex is None:
        return Outcome(False, False, False, f"planner: {plan.reason}", seconds, plan, plans=plans, **of)
    reason = ex.reason if ex.planned else f"motion: {ex.reason}"
    return Outcome(ex.planned, ex.grasped, ex.placed, reason, seconds, plan, ex, plans, **of)


def run_task(
    task: Task,
    preset: Preset,
    ik,
    seed: int = 0,
    settings: PlannerSettings | None = None,
    replans: int = REPLANS,
    on_plan=None,
    motion: MotionSettings = MOTION,
) -> Outcome:
    """Plan and execute task.goal for task.query relative to task.anchor, planning again (at most
    `replans` times) where a plan gives the arm nothing to execute; on_plan(problem, plan, k), if
    given, sees each plan before the arm tries it."""
    t0 = time.perf_counter()
    problem = arm_problem(task)
    plan, ex, plans = plan_and_pick(task.world, problem, preset, ik, seed, settings, replans, on_plan, motion)
    return outcome(plan, ex, time.perf_counter() - t0, plans)
