"""Pick and place executed by the Panda in MuJoCo: the actuators track ruckig trajectories
between placo IK waypoints; the fingers, opened just wider than the object, close on it and hold it
by friction alone; the object is released 2 cm above its planned pose and left to settle.  Outcomes
are measured.

waypoints: observe -> home -> (above the pregrasp, where the way from home would pass through the
scene) -> pregrasp -> grasp | close | lift -> carry (above the placement, clear of the scene) ->
standoff (10 cm above the placement) -> release (2 cm above, paper) | open | retreat -> depart
(straight up to the carry height) -> home.  From pregrasp to depart the TCP moves along straight
lines, and then, where the arm can, straight to above home.

`pick_and_place` takes the planner's result as it is: its ranked placements, the seen scene and
the query's footprint.  It chooses a grasp whose approach from home clears the scene, then the
first placement (in placements.py's order) that the hand, the carried object and the arm can all
reach without touching the scene (arm_check.py), runs that motion and measures the outcome.
"""

from dataclasses import dataclass, field

import mujoco
import numpy as np
from scipy.spatial import Delaunay, cKDTree

from .. import config as C
from ..planning.planner import PlanResult, Problem, seen_for
from ..world import panda
from ..world import predicates as P
from ..world.transform import motion
from . import grasp as G
from .arm_check import CHECK_LINKS, PLACE_CLEAR, ArmChecker
from .grasp import PREGRASP
from .placements import clearance, goal_slack, placement_order, with_unseen_back
from .trajectory import Trajectory, chain, limits

PANDA_HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)  # the standard Franka ready pose
OPEN, CLOSED = 0.04, -C.GRIP_SQUEEZE  # finger targets: fully open (home); past contact, so the grip force is ~ constant
FINGER_SPEED = 0.05  # our choice: finger speed limit (m/s), as the Franka Hand's
LIFT = 0.10  # our choice: lift at least 10 cm after grasping ...
LIFT_MIN = 0.05  # ... or 5 cm far from the base, where the arm cannot lift 10 cm straight up
CARRY_CLEARANCE = 0.05  # our choice: carry the object 5 cm above the highest point in view
CARRY_MARGIN = (
    0.005  # our choice: the carried object keeps 5 mm from the scene's points (a few allowed, PLACE_CLEAR) ...
)
ABOVE_SUPPORT = (
    0.02  # ... counting those more than 2 cm above its support (also for the move from home to the pregrasp)
)
STANDOFF = 0.10  # our choice: a standoff 10 cm above the planned placement
HEIGHT_STEP = 0.05  # our choice: where the carry height is out of reach, try 5 cm lower each time
LINE_STEP = 0.025  # our choice: straight-line moves are IK-solved every 2.5 cm
HOME_SAMPLES = 20  # our choice: the joint-space move home is checked against the scene at 20 configurations
HAND_STEP = 0.01  # our choice: on a joint-space move the hand is checked every 0.01 rad (1 cm at 1 m)
HAND_REACH = 0.21  # the gripper's boxes lie within 21 cm of the TCP
ENTRY_ABOVE = 0.15  # our choice: where the move from home to a pregrasp meets the scene, go by way of the TCP
# 15 cm above the highest point in view, over the pregrasp
CLOSE_TIME = 1.5  # our choice: seconds to close (fingers move at FINGER_SPEED, then the force builds)
GRASPS_TRIED = 8  # our choice: the motion is sought with the 8 best grasps whose way in clears the arm ...
GRASPS_PLANNED = (8, 32)  # ... found among the 8 best grasps (grasp.ranked_grasps), or the 32 best where none of those
TRACK_LEAD = np.array(panda.PANDA_KV) / np.array(panda.PANDA_KP)  # velocity feed-forward (s), see _run
FRAME_EVERY = 25  # record a viewer frame every 25 physics steps (20 frames per simulated second)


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
    no_placement: bool = False  # grasps were found, but no placement of the plan the arm can reach with one


@dataclass
class ArmView:
    """The clouds pick and place works with, cut once from the problem and the plan."""

    cloud: np.ndarray  # (Nq, 3) the query as seen
    scene: np.ndarray  # everything else the camera saw
    anchor: np.ndarray  # the anchor's points
    o_j: np.ndarray  # the anchor's centroid, as the planner took it
    others: np.ndarray  # the other objects' points (not the kitchen's)
    walls: np.ndarray  # the kitchen's points (label 0)
    raised: np.ndarray  # the scene's points above the query's support: obstacles for the arm
    raised_tree: cKDTree  # ... with the other objects' unseen backs, for the carried object
    carried: np.ndarray  # the query's cloud with its unseen back
    seen: object  # seen_scene.SeenScene
    foot: object  # the query's footprint ...
    ring: object  # ... and the ring around it
    stand: float  # the height of the surface the query stands on
    hidden: float  # how much of the query's foot the camera did not see
    carry_z: float  # the carried object's bottom goes this high
    scene_tree: cKDTree  # the scene's points, for the hand on its approach line ...
    way_in_tree: cKDTree  # ... and the raised ones with the query's own, for the hand on its way in

    @staticmethod
    def of(problem: Problem, result: PlanResult) -> "ArmView":
        lab = np.asarray(problem.labels)
        pts = problem.points
        cloud, scene = pts[lab == problem.query], pts[lab != problem.query]
        seen, (foot, ring) = (result.seen, result.footprint) if result.seen is not None else seen_for(problem)
        stand = seen.stand
        others = pts[(lab != problem.query) & (lab > 0)]
        raised = scene[scene[:, 2] > stand + ABOVE_SUPPORT]
        # the carried object meets the objects' unseen backs too (taken HIDDEN_FAR further in +x)
        tree = cKDTree(np.concatenate([raised, with_unseen_back(others[others[:, 2] > stand + ABOVE_SUPPORT])]))
        return ArmView(
            cloud,
            scene,
            pts[lab == problem.anchor],
            result.o_j,
            others,
            pts[lab == 0],
            raised,
            tree,
            with_unseen_back(cloud),
            seen,
            foot,
            ring,
            stand,
            cloud[:, 2].min() - stand,
            np.percentile(scene[:, 2], 99.9) + CARRY_CLEARANCE,
            cKDTree(scene),
            cKDTree(np.concatenate([raised, cloud])),
        )


@dataclass
class Motion:
    """A grasp and a placement the arm can execute together, with every waypoint and line."""

    delta: np.ndarray
    M: np.ndarray  # M(delta), 4x4
    grasp: G.Grasp
    entry: list  # joint waypoints from home to the pregrasp: [q_pre], or by way of above it (entry_path)
    waypoints: dict
    lines: dict
    home_line: list

    @property
    def q_pre(self) -> np.ndarray:
        return self.entry[-1]


def straight_line(ik, q0, T0, T1, step=LINE_STEP):
    """Joint waypoints that move the TCP from T0 (at q0) to T1 along a straight line (orientation
    interpolated), ending at T1; None when a point on the line cannot be reached."""
    from scipy.spatial.transform import Rotation, Slerp

    n = max(1, int(np.ceil(np.linalg.norm(T1[:3, 3] - T0[:3, 3]) / step)))
    slerp = Slerp([0, 1], Rotation.from_matrix([T0[:3, :3], T1[:3, :3]]))
    out, q = [], q0
    for s in np.linspace(0, 1, n + 1)[1:]:
        T = np.eye(4)
        T[:3, :3] = slerp(s).as_matrix()
        T[:3, 3] = (1 - s) * T0[:3, 3] + s * T1[:3, 3]
        r = ik.solve(T, q)
        if not r.ok:
            return None
        out.append(r.q)
        q = r.q
    return out


def _heights(top, bottom, step=HEIGHT_STEP):
    """Heights from top down to bottom (both included), step apart: the fallbacks for a high waypoint."""
    return [top] if top <= bottom else list(np.arange(top, bottom, -step)) + [bottom]


def carried_clear(ik, qs, g, cloud, obstacles, margin=CARRY_MARGIN):
    """The object held by grasp g (its cloud as seen), carried along the joint path qs, keeps `margin`
    from the obstacle points (an array, or a cKDTree of them built once for many calls) and holds none
    inside its cloud's convex hull, at every configuration (a few points allowed for sensor noise).
    The hull matters: the cloud is the object's surface, so an edge that cuts into the carried object
    can lie more than `margin` from every point of it (the large box's top edge can cut into a carton)."""
    tree = obstacles if isinstance(obstacles, cKDTree) else cKDTree(np.asarray(obstacles).reshape(-1, 3))
    if tree.n == 0:
        return True
    inv = np.linalg.inv(g.T)
    in_hand = cloud @ inv[:3, :3].T + inv[:3, 3]  # the object in the TCP frame
    hull, mid = Delaunay(in_hand), in_hand.mean(0)
    radius = float(np.linalg.norm(in_hand - mid, axis=1).max())
    for q in qs:
        T = ik.fk(q)
        d, _ = tree.query(in_hand @ T[:3, :3].T + T[:3, 3], distance_upper_bound=margin)
        near = int(np.isfinite(d).sum())
        close = tree.query_ball_point(T[:3, :3] @ mid + T[:3, 3], radius)  # obstacle points that may lie inside
        if close:
            local = (tree.data[close] - T[:3, 3]) @ T[:3, :3]  # into the TCP frame
            near += int((hull.find_simplex(local) >= 0).sum())
        if near > PLACE_CLEAR:
            return False
    return True


def _motion(ik, g, approach, M, carry_z):
    """Waypoints (grasp, lift, carry, standoff, release, retreat, depart) and the straight-line moves that
    end at them, for grasp g (reached by the line `approach` from its pregrasp) and placement motion M,
    or None when any of them is out of reach.
    The object is carried with the TCP at height carry_z, clear of the scene; where the arm cannot
    lift (or carry) that high at the object's spot (far from the base), the highest height it
    reaches is used, down to LIFT_MIN above the grasp (STANDOFF above the placement); the carry
    line then climbs on its way."""

    def at(T, z=None, dz=0.0):
        T = T.copy()
        T[2, 3] = (T[2, 3] if z is None else z) + dz
        return T

    T_place = M @ g.T
    T_standoff, T_release = at(T_place, dz=STANDOFF), at(T_place, dz=C.RELEASE)
    T_retreat = T_release.copy()
    T_retreat[:3, 3] -= PREGRASP * T_release[:3, 2]  # back out along the approach
    # every move near the scene follows a straight line of the TCP, not a joint-space arc;
    # each line starts where the previous one ended, and its last point is the waypoint
    lines = {"approach": approach}
    q = approach[-1]
    lifts = [at(g.T, z) for z in _heights(max(carry_z, g.T[2, 3] + LIFT), g.T[2, 3] + LIFT_MIN)]
    carries = [at(T_place, z) for z in _heights(max(carry_z, T_place[2, 3] + STANDOFF), T_place[2, 3] + STANDOFF)]
    departs = [at(T_retreat, z) for z in _heights(max(carry_z, T_retreat[2, 3]), T_retreat[2, 3])]
    T0 = g.T
    for name, targets in (
        ("lift", lifts),
        ("carry", carries),
        ("standoff", [T_standoff]),
        ("release", [T_release]),
        ("retreat", [T_retreat]),
        ("depart", departs),
    ):
        found = _first_line(ik, q, T0, targets)
        if found is None:
            return None
        lines[name], T1 = found
        q, T0 = lines[name][-1], T1
    waypoints = {("grasp" if name == "approach" else name): line[-1] for name, line in lines.items()}
    return waypoints, lines


def _first_line(ik, q, T0, targets):
    """The straight line from T0 (at q) to the first of the targets it reaches: (line, target) or None."""
    for T1 in targets:
        line = straight_line(ik, q, T0, T1)
        if line is not None:
            return line, T1
    return None


def home_path(ik, q_depart, q_home):
    """From the depart pose: a straight line to above home keeping the hand's orientation (where the
    arm can), then the joint-space move home. Returns the line and joint samples of that last move,
    which is checked against the scene: an arc from a low, folded pose (a rim grasp's hand is turned
    ~170 degrees from home's) can sweep the hand down through what it just placed."""
    T_dep = ik.fk(q_depart)
    T_mid = T_dep.copy()
    T_mid[:3, 3] = ik.fk(q_home)[:3, 3]
    line = straight_line(ik, q_depart, T_dep, T_mid) or []
    start = line[-1] if line else q_depart
    return line, list(np.linspace(start, q_home, HOME_SAMPLES))


def hand_clear(T_place, width, scene):
    """The gripper (fingers, hand, wrist) at the standoff and release poses above a placement holds
    no scene points, a few for sensor noise: the hand must not come down on the anchor or a neighbour."""
    for dz in (STANDOFF, C.RELEASE):
        T = T_place.copy()
        T[2, 3] += dz
        if G.count_collisions(T, width, scene) > PLACE_CLEAR:
            return False
    return True


def _run(world, traj, finger, ex, record=True):
    """Track a joint trajectory (positions and velocities); the finger command moves toward `finger`
    at FINGER_SPEED. MuJoCo's position actuator pushes kp (target - q) - kv q', which lags a moving
    target; a target led by TRACK_LEAD q'_des makes it kp (q_des - q) + kv (q'_des - q'), so the arm
    follows the very path that was checked against the scene."""
    step = FINGER_SPEED * C.TIMESTEP
    for n, (q, qd) in enumerate(zip(traj.q, traj.qd)):
        world.data.ctrl[:7] = q + TRACK_LEAD * qd
        world.data.ctrl[7:9] += np.clip(finger - world.data.ctrl[7:9], -step, step)
        mujoco.mj_step(world.model, world.data)
        if record and n % FRAME_EVERY == 0:
            ex.frames.append(world.data.qpos.copy())


def _tcp(world):
    return world.data.site_xpos[world.model.site("panda/tcp").id].copy()


def _hold(world, finger, seconds, ex):
    q = np.repeat(world.data.ctrl[None, :7], int(seconds / C.TIMESTEP), 0)
    _run(world, Trajectory(np.arange(len(q)) * C.TIMESTEP, q, np.zeros_like(q), np.zeros_like(q), limits()), finger, ex)


def hand_clear_along(ik, qs, width, tree: cKDTree, allowed=PLACE_CLEAR):
    """The open gripper's boxes (grasp.gripper_boxes, the fingers FINGER_CLEARANCE wider) hold at
    most `allowed` of the tree's points all along the joint-space path through qs, checked every
    HAND_STEP radians of the joint that moves most (the arm's links are ArmChecker's)."""
    boxes = G.gripper_boxes(width, G.FINGER_CLEARANCE)
    points = tree.data
    for q0, q1 in zip(qs[:-1], qs[1:]):
        n = int(np.ceil(np.abs(np.subtract(q1, q0)).max() / HAND_STEP)) + 1
        for q in np.linspace(q0, q1, max(n, 2)):
            T = ik.fk(q)
            near = points[tree.query_ball_point(T[:3, 3], HAND_REACH)]
            if len(near) > allowed and G.count_collisions(T, width, near, boxes) > allowed:
                return False
    return True


def entry_path(ik, view, g, q_pre, q_home, arm_hand):
    """Joint waypoints from home to the pregrasp that clear the scene with the arm and hand, and the
    object itself with the hand, ending at the pregrasp: the joint-space move straight there, or,
    where that passes through them, a joint-space move to ENTRY_ABOVE above the highest point in
    view, over the pregrasp, and a straight line down to it. None where neither clears."""

    def clear(waypoints, arm_at):  # the hand along the joint-space path through waypoints, the arm at arm_at
        return arm_hand.clear(arm_at, view.raised) and hand_clear_along(ik, waypoints, g.width, view.way_in_tree)

    if clear([q_home, q_pre], np.linspace(q_home, q_pre, HOME_SAMPLES)):
        return [q_pre]
    T_pre = g.pregrasp()
    T_up = T_pre.copy()
    T_up[2, 3] = max(T_pre[2, 3], np.percentile(view.scene[:, 2], 99.9) + ENTRY_ABOVE)
    up = ik.solve_any(T_up, q_home)
    if not up.ok or not clear([q_home, up.q], np.linspace(q_home, up.q, HOME_SAMPLES)):
        return None
    down = straight_line(ik, up.q, T_up, T_pre)
    return [up.q] + down if down is not None and clear([up.q] + down, down) else None


def reachable_grasps(ik, view, grasps, q_home, arm, arm_hand, limit=None):
    """The grasps (grasp.plan_grasps) with a way from home to the pregrasp that clears the scene
    with the arm and hand (entry_path), and whose straight line in clears it with the hand all along
    and with the forearm: (grasp, entry, approach line) each, the first `limit` of them."""
    out = []
    for g, q_pre, _ in grasps:
        if limit is not None and len(out) >= limit:
            break
        entry = entry_path(ik, view, g, q_pre, q_home, arm_hand)
        approach = straight_line(ik, entry[-1], g.pregrasp(), g.T) if entry is not None else None
        if approach is None or not hand_clear_along(ik, approach, g.width, view.scene_tree):
            continue
        if arm.clear(approach, view.raised):
            out.append((g, entry, approach))
    return out


def first_motion(ik, view, grasps, order, q_home, arm, arm_hand):
    """The first placement of `order` (delta, rank, turn) with a grasp that the hand, the carried
    object and the arm all execute clear of the scene: (Motion, rank, turn, counts), where counts
    tallies the refusals by cause (and None for the motion when none is found)."""
    counts = {"tried": 0, "hand": 0, "arm": 0, "carry": 0}
    for delta, rank, turn in order:
        counts["tried"] += 1
        M = motion(delta, view.cloud.mean(0), view.o_j)
        after = np.concatenate([view.scene, view.cloud @ M[:3, :3].T + M[:3, 3]])  # the object stands there after
        for g, entry, approach in grasps:
            if not hand_clear(M @ g.T, g.width, view.scene):
                counts["hand"] += 1
                continue
            found = _motion(ik, g, approach, M, view.carry_z + g.T[2, 3] - view.stand)
            if found is None:
                continue
            sol, lines = found
            if not carried_clear(ik, lines["carry"], g, view.carried, view.raised_tree):
                counts["carry"] += 1  # the object in the hand would hit the scene on its way
                continue
            if not arm.clear(lines["standoff"] + lines["release"], view.scene):
                counts["arm"] += 1  # the forearm would hit the scene on the way down
                continue
            home_line, arc = home_path(ik, sol["depart"], q_home)
            if not arm_hand.clear(arc, after):
                counts["arm"] += 1  # ... or on the way home
                continue
            return Motion(delta, M, g, entry, sol, lines, home_line), rank, turn, counts
    return None, -1, 0.0, counts


def _unreachable(counts):
    if not counts["tried"]:
        return "the goal fails on the clouds at every placement the planner found"
    return (
        "placement pose unreachable for every grasp"
        + (f" (the hand would hit the scene for {counts['hand']} grasp-placement pairs)" if counts["hand"] else "")
        + (f" (the arm would hit the scene for {counts['arm']})" if counts["arm"] else "")
        + (f" (the carried object would hit the scene for {counts['carry']})" if counts["carry"] else "")
    )


def pick_and_place(world, problem: Problem, result: PlanResult, ik, goal: tuple | None = None) -> Execution:
    """Execute the planner's result for problem.query: choose a grasp and a placement (the module's
    docstring), then observe -> home -> pregrasp -> grasp | close | lift -> carry -> standoff ->
    release | open | retreat -> depart -> home, and measure grasp and placement."""
    ex = Execution()
    goal = goal or problem.goal
    view = ArmView.of(problem, result)
    q_obs, q_home = world.data.qpos[world.arm_qpos].copy(), np.array(PANDA_HOME)
    arm, arm_hand = ArmChecker(world), ArmChecker(world, CHECK_LINKS + ("panda_link7",))
    planned, grasps = 0, []  # the best few grasps first; more of them where none of those clears the arm
    for found in G.ranked_grasps(view.cloud, view.scene, ik, q_home, support_z=view.stand):
        planned += len(found)
        grasps += reachable_grasps(ik, view, found, q_home, arm, arm_hand, limit=GRASPS_TRIED - len(grasps))
        if len(grasps) >= GRASPS_TRIED or planned >= GRASPS_PLANNED[1] or (grasps and planned >= GRASPS_PLANNED[0]):
            break
    if not planned:
        ex.planned, ex.reason = False, "no collision-free reachable grasp"
        return ex
    if not grasps:
        ex.planned, ex.reason = False, "no grasp whose approach from home is reachable and clears the scene"
        return ex
    chosen, ex.rank, ex.turn, counts = first_motion(
        ik, view, grasps, placement_order(result, view, goal), q_home, arm, arm_hand
    )
    if chosen is None:
        ex.planned, ex.no_placement, ex.reason = False, True, _unreachable(counts)
        return ex
    placed = view.cloud @ chosen.M[:3, :3].T + chosen.M[:3, 3]
    ex.clearance, ex.slack = clearance(placed, view.others, view.walls), goal_slack(placed, view.anchor, goal)
    ex.delta, ex.grasp = chosen.delta, chosen.grasp
    ex.waypoints = {"observe": q_obs, "home": q_home, "pregrasp": chosen.q_pre, **chosen.waypoints}
    com0 = run_motion(world, ik, problem.query, chosen, q_obs, q_home, ex)
    if ex.grasped:
        measure(world, problem, goal, chosen.M, com0, ex)
    return ex


def run_motion(world, ik, query, m: Motion, q_obs, q_home, ex: Execution) -> np.ndarray:
    """Track the chosen motion in MuJoCo, recording frames; ex.grasped says whether the object rose
    with the hand (at least half the lift, moving as the hand did within 3 cm). Returns the object's
    centre of mass before the pick."""
    sol, lines = m.waypoints, m.lines
    b = world.body_ids[query - 1]
    com0 = world.data.xipos[b].copy()
    # --- pick
    wide = G.opening(m.grasp.width)  # the fingers opened just wider than the object, as every check assumes
    _run(world, chain([q_obs, q_home] + m.entry + lines["approach"]), wide, ex)
    _hold(world, CLOSED, CLOSE_TIME, ex)  # close the fingers
    tcp0 = _tcp(world)
    _run(world, chain([sol["grasp"]] + lines["lift"]), CLOSED, ex)
    tcp1, com1 = _tcp(world), world.data.xipos[b].copy()
    lift = ik.fk(sol["lift"])[2, 3] - ik.fk(sol["grasp"])[2, 3]  # the planned lift, LIFT_MIN or more
    ex.grasped = bool(com1[2] - com0[2] > 0.5 * lift and np.linalg.norm((com1 - com0) - (tcp1 - tcp0)) < 0.03)
    if not ex.grasped:
        ex.reason = "the object was not lifted with the hand"
        _run(world, chain([sol["lift"], q_home]), wide, ex)
        return com0
    # --- place
    _run(world, chain([sol["lift"]] + lines["carry"] + lines["standoff"] + lines["release"]), CLOSED, ex)
    world.data.ctrl[7:9] = world.data.qpos[world.finger_qpos]  # release the squeeze at once (a gripper's
    _hold(world, wide, 0.8, ex)  # stop), then open: 2 cm above the pose
    _run(world, chain([sol["release"]] + lines["retreat"] + lines["depart"] + m.home_line + [q_home]), wide, ex)
    _hold(world, OPEN, C.EVAL_SETTLE_STEPS * C.TIMESTEP, ex)  # let it settle
    return com0


def back_to_observe(world, q_obs, ex: Execution) -> None:
    """From home back to the observing pose, the way the motion came, so the camera sees the scene again."""
    _run(world, chain([np.array(PANDA_HOME), np.asarray(q_obs, float)]), OPEN, ex)


def measure(world, problem: Problem, goal: tuple, M, com0, ex: Execution) -> None:
    """The outcome by ground truth: the goal holds (on every term of the problem), and the centre of
    mass ended within STABLE_DIST of where M(delta) puts it."""
    mujoco.mj_forward(world.model, world.data)
    b = world.body_ids[problem.query - 1]
    terms = [(goal, problem.anchor)] + list(problem.more)
    truth = P.ground_truth(world, [(problem.query, a) for _, a in terms])
    ex.goal_holds = bool(all(row[P.INDEX[p]] for row, (g, _) in zip(truth, terms) for p in g))
    target = M[:3, :3] @ com0 + M[:3, 3]  # where the planned motion puts the centre of mass
    ex.moved = float(np.linalg.norm(world.data.xipos[b] - target))
    ex.placed = ex.goal_holds and ex.moved < C.STABLE_DIST
    ex.reason = (
        "ok"
        if ex.placed
        else (
            "goal does not hold after settling"
            if not ex.goal_holds
            else "the object ended more than 5 cm from its planned pose"
        )
    )
