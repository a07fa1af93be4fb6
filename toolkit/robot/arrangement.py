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

from .. import config as C
from ..planning import Preset, Problem
from ..world import seeds
from ..world.predicates import goal_holds
from ..world.sensing import Sensor
from .controller import back_to_observe
from .pipeline import REPLANS, outcome, plan_and_pick


@dataclass
class SequenceOutcome:
    steps: list = field(default_factory=list)  # pipeline.Outcome per step done (the run stops at the first failed one)
    holds_at_end: list = field(default_factory=list)  # per step: its terms hold when the last step is done

    @property
    def success(self) -> bool:
        """Every step was placed and every step's terms still hold at the end."""
        return bool(self.holds_at_end) and all(self.holds_at_end) and all(s.placed for s in self.steps)


def run_sequence(
    world,
    steps: list,
    preset: Preset,
    ik,
    seed: int = 0,
    obs=None,
    replans: int = REPLANS,
    on_plan=None,
    on_step=None,
    on_frame=None,
    on_start=None,
    first_plan=None,
) -> SequenceOutcome:
    """Sense, plan, pick and place each step in turn; obs: the first view, if already sensed;
    replans: how often a step may plan again (pipeline.plan_and_pick); step k plans with seed
    step_seed(seed, k).  on_plan(k, problem, plan, try), if given, sees each plan of step k before
    the arm tries it; on_step(k, outcome) each step once it is done (a viewer draws them);
    on_frame(k, qpos, phase) each frame of step k's motion as the simulation makes it (a live view);
    on_start(k) as step k starts, before it senses and plans; first_plan: step 0's plan, already made
    on `obs` with seeds.step_seed(seed, 0) (the classroom's Plan), used instead of planning it again."""
    out, q_obs = SequenceOutcome(), world.data.qpos[world.arm_qpos].copy()
    with Sensor(world) as sensor:
        for k, (query, terms) in enumerate(steps):
            if on_start is not None:
                on_start(k)
            if obs is None or k > 0:
                obs = sensor.observe(noise=True, rng=seeds.rng("step view", seed, k))
            shown = None if on_plan is None else (lambda p, plan, t, k=k: on_plan(k, p, plan, t))
            live = None if on_frame is None else (lambda q, phase, k=k: on_frame(k, q, phase))
            first = first_plan if k == 0 else None
            step = _step(world, obs, query, terms, preset, ik, seeds.step_seed(seed, k), replans, shown, live, first)
            out.steps.append(step)
            if on_step is not None:
                on_step(k, step)
            if step.execution is not None and step.execution.planned:
                back_to_observe(world, q_obs, step.execution.frames)
            if not step.placed:
                break
    if len(out.steps) == len(steps) and all(s.placed for s in out.steps):
        out.holds_at_end = [goal_holds(world, q, t) for q, t in steps]
    return out


def _step(world, obs, query, terms, preset, ik, seed, replans, on_plan, on_frame, first):
    """One step on the view `obs`: its problem as the arm poses it, planned and picked and placed."""
    problem = Problem(obs.points, obs.labels, query, terms, obs.camera, reach=C.REACH, check_support=True)
    plan, ex, plans = plan_and_pick(
        world, problem, preset, ik, seed, replans=replans, on_plan=on_plan, on_frame=on_frame, first=first
    )
    return outcome(plan, ex, plans=plans, query=query, terms=terms, problem=problem)
