"""Arrangements in sequence (ours): steps carried out one after another by the Panda.

    outcome = run_sequence(world, steps, preset, ik, seed)

steps: [(query, [(goal, anchor), ...]), ...].  Before each step the camera senses the scene
again, as the steps before left it; the step is planned on that cloud (within reach, held up by
what the camera saw, every term at once; planned again where a plan gives the arm nothing to
execute, pipeline.plan_and_pick), picked and placed, and the arm goes back to its observing pose.
At the end the ground truth judges every step's terms once more: a later placement may have pushed
an earlier object out of its goal.
"""

from dataclasses import dataclass, field

import numpy as np

from .. import config as C
from ..planning import Preset, Problem
from ..world.predicates import goal_holds
from ..world.sensing import Sensor
from .controller import back_to_observe
from .pick_place import Execution
from .pipeline import REPLANS, plan_and_pick

SENSE_SEED = 5  # our choice: the sensor noise of step k's view is seeded (seed, SENSE_SEED, k)


@dataclass
class StepOutcome:
    query: int
    terms: list
    planned: bool  # a placement was found and the arm could reach it
    grasped: bool
    placed: bool  # right after this step: its terms hold and the object ended near its planned pose
    reason: str
    execution: Execution | None = None
    plan: object = None
    problem: object = None  # the step's planning problem, on what the camera saw before it


@dataclass
class SequenceOutcome:
    steps: list = field(default_factory=list)  # StepOutcome per step done (the run stops at the first failed one)
    holds_at_end: list = field(default_factory=list)  # per step: its terms hold when the last step is done

    @property
    def success(self) -> bool:
        """Every step was placed and every step's terms still hold at the end."""
        return bool(self.holds_at_end) and all(self.holds_at_end) and all(s.placed for s in self.steps)


def run_sequence(
    world, steps: list, preset: Preset, ik, seed: int = 0, obs=None, replans: int = REPLANS
) -> SequenceOutcome:
    """Sense, plan, pick and place each step in turn; obs: the first view, if already sensed;
    replans: how often a step may plan again (pipeline.plan_and_pick)."""
    out = SequenceOutcome()
    q_obs = world.data.qpos[world.arm_qpos].copy()
    with Sensor(world) as sensor:
        for k, (query, terms) in enumerate(steps):
            if obs is None or k > 0:
                obs = sensor.observe(noise=True, rng=np.random.default_rng([seed, SENSE_SEED, k]))
            (goal, anchor), *more = terms
            problem = Problem(obs.points, obs.labels, query, anchor, goal, obs.camera, C.REACH, True, more=tuple(more))
            plan, ex, _ = plan_and_pick(world, problem, preset, ik, seed * 10 + k, replans=replans)
            if ex is None:
                why = f"planner: {plan.reason}"
                out.steps.append(StepOutcome(query, terms, False, False, False, why, None, plan, problem))
                break
            reason = ex.reason if ex.planned else f"motion: {ex.reason}"
            out.steps.append(StepOutcome(query, terms, ex.planned, ex.grasped, ex.placed, reason, ex, plan, problem))
            if ex.planned:
                back_to_observe(world, q_obs, ex.frames)
            if not ex.placed:
                break
    if len(out.steps) == len(steps) and all(s.placed for s in out.steps):
        out.holds_at_end = [goal_holds(world, q, t) for q, t in steps]
    return out
