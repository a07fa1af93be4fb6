"""Pick and place: the planner's result executed by the Panda in MuJoCo, and the outcome measured.

    ex = pick_and_place(world, problem, plan, ik)          # MOTION's choices
    ex = pick_and_place(world, problem, plan, ik, s=dataclasses.replace(MOTION, tilts=()))

It takes the planner's result as it is: its ranked placements, the seen scene and the query's
footprint.  It chooses grasps whose way in from home clears the scene (grasp.py, motion.py), then
the first placement (in placements.py's order) that the hand, the carried object and the arm can
all reach without touching the scene (clearance.py), runs that motion (controller.py) and
measures the outcome by ground truth.
"""

from dataclasses import dataclass, field

import mujoco
import numpy as np

from .. import config as C
from ..planning.problem import PlanResult, Problem
from ..world import panda
from ..world.predicates import goal_holds
from . import grasp as G
from .clearance import WITH_WRIST, ArmChecker
from .controller import FrameLog, grip_force, run_motion
from .motion import ArmView, first_motion, reachable_grasps
from .placements import clearance, goal_slack, placement_order
from .settings import MOTION, MotionSettings


@dataclass
class Execution:
    planned: bool = True
    grasped: bool = False
    placed: bool = False
    reason: str = ""
    grasp: object = None
    delta: object = None  # the placement executed (the plan's best, or the next reachable)
    waypoints: dict = field(default_factory=dict)
    frames: list = field(default_factory=list)  # qpos snapshots for the viewer
    moved: float = float("nan")  # distance of the settled object from its planned pose
    goal_holds: bool = False
    rank: int = -1  # the executed placement's place in the planner's ranking
    clearance: float = float("nan")  # its clearance from the other objects' points (m) ...
    slack: float = float("nan")  # ... and the goal's slack on the clouds (m), at its executed height
    turn: float = 0.0  # how far (rad) it was turned from the planned yaw (turned_placements)
    grip: float = float("nan")  # the force each finger squeezed with (N)
    no_placement: bool = False  # grasps were found, but no placement of the plan the arm can reach with one


def _unreachable(counts) -> str:
    if not counts["tried"]:
        return "the goal fails on the clouds at every placement the planner found"
    return (
        "placement pose unreachable for every grasp"
        + (f" (the hand would hit the scene for {counts['hand']} grasp-placement pairs)" if counts["hand"] else "")
        + (f" (the arm would hit the scene for {counts['arm']})" if counts["arm"] else "")
        + (f" (the carried object would hit the scene for {counts['carry']})" if counts["carry"] else "")
    )


def choose_grasps(ik, view: ArmView, q_home, arm, arm_hand, s: MotionSettings = MOTION) -> tuple:
    """(how many grasps were found, those with a clear way in): the best few first, more of them
    where none of those clears the arm (s.grasps_tried among s.grasps_planned)."""
    planned, grasps = 0, []
    for found in G.ranked_grasps(view.cloud, view.scene, ik, q_home, support_z=view.stand, s=s):
        planned += len(found)
        grasps += reachable_grasps(ik, view, found, q_home, arm, arm_hand, limit=s.grasps_tried - len(grasps), s=s)
        few, many = s.grasps_planned
        if len(grasps) >= s.grasps_tried or planned >= many or (grasps and planned >= few):
            break
    return planned, grasps


def pick_and_place(
    world,
    problem: Problem,
    result: PlanResult,
    ik,
    s: MotionSettings = MOTION,
    on_frame=None,
) -> Execution:
    """Execute the planner's result for problem.query: choose a grasp and a placement (the module's
    docstring), then observe -> home -> pregrasp -> grasp | close | lift -> carry -> standoff ->
    release | open | retreat -> depart -> home, and measure grasp and placement.  on_frame(qpos,
    phase), if given, sees each recorded frame as the simulation makes it (controller.FrameLog)."""
    ex = Execution(frames=FrameLog(on_frame))
    goal = problem.goal  # the first term's: the placements are ordered and measured by it
    view = ArmView.of(problem, result, s)
    q_obs, q_home = world.data.qpos[world.arm_qpos].copy(), np.array(panda.PANDA_HOME)
    arm, arm_hand = ArmChecker(world, s=s), ArmChecker(world, WITH_WRIST, s)
    planned, grasps = choose_grasps(ik, view, q_home, arm, arm_hand, s)
    if not planned:
        ex.planned, ex.reason = False, "no collision-free reachable grasp"
        return ex
    if not grasps:
        ex.planned, ex.reason = False, "no grasp whose approach from home is reachable and clears the scene"
        return ex
    order = placement_order(result, view, goal)
    chosen, ex.rank, ex.turn, counts = first_motion(ik, view, grasps, order, q_home, arm, arm_hand, s)
    if chosen is None:
        ex.planned, ex.no_placement, ex.reason = False, True, _unreachable(counts)
        return ex
    placed = view.cloud @ chosen.M[:3, :3].T + chosen.M[:3, 3]
    ex.clearance, ex.slack = clearance(placed, view.others, view.walls), goal_slack(placed, view.anchor, goal)
    ex.delta, ex.grasp = chosen.delta, chosen.grasp
    ex.waypoints = {"observe": q_obs, "home": q_home, "pregrasp": chosen.q_pre, **chosen.waypoints}
    ex.grip = grip_force(view.carried, s)
    ex.grasped, com0 = run_motion(world, ik, problem.query, chosen, q_obs, q_home, ex.frames, s, ex.grip)
    if ex.grasped:
        measure(world, problem, chosen.M, com0, ex)
    else:
        ex.reason = "the object was not lifted with the hand"
    return ex


def measure(world, problem: Problem, M, com0, ex: Execution) -> None:
    """The outcome by ground truth: the goal holds (on every term of the problem), and the centre of
    mass ended within STABLE_DIST of where M(delta) puts it."""
    mujoco.mj_forward(world.model, world.data)
    b = world.body_ids[problem.query - 1]
    ex.goal_holds = goal_holds(world, problem.query, problem.terms)
    target = M[:3, :3] @ com0 + M[:3, 3]  # where the planned motion puts the centre of mass
    ex.moved = float(np.linalg.norm(world.data.xipos[b] - target))
    ex.placed = ex.goal_holds and ex.moved < C.STABLE_DIST
    if ex.placed:
        ex.reason = "ok"
    elif not ex.goal_holds:
        ex.reason = "goal does not hold after settling"
    else:
        ex.reason = f"the object ended more than {C.STABLE_DIST * 100:.0f} cm from its planned pose"
