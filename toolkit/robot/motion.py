"""The motion of pick and place: the clouds it works with, its waypoints, the straight lines between
them, and the search for a grasp and a placement the arm executes clear of the scene.

waypoints: home -> (above the pregrasp, where the way from home would pass through the scene) ->
pregrasp -> grasp | lift -> carry (above the placement, clear of the scene) -> standoff (above the
placement) -> release (2 cm above, paper) | retreat -> depart (straight up to the carry height) ->
home.  From pregrasp to depart the TCP moves along straight lines (`straight_line`), and then, where
the arm can, straight to above home (`home_path`).  Poses are named X_AB (robot/__init__.py):
X_WG the TCP in the world; M = M(delta) moves the object, so X_WGplace = M X_WG.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation, Slerp

from ..planning.problem import PlanResult, Problem, seen_for
from ..world.transform import motion
from .clearance import carried_clear, hand_clear, hand_clear_along
from .grasp import Grasp
from .placements import with_unseen_back
from .settings import MOTION, MotionSettings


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
    unseen_foot: float  # the height of the query's foot the camera did not see (its lowest point over `stand`)
    top: float  # the highest point in view
    carry_bottom: float  # the carried object's bottom goes this high
    scene_tree: cKDTree  # the scene's points, for the hand on its approach line ...
    way_in_tree: cKDTree  # ... and the raised ones with the query's own, for the hand on its way in

    @staticmethod
    def of(problem: Problem, result: PlanResult, s: MotionSettings = MOTION) -> "ArmView":
        lab = np.asarray(problem.labels)
        pts = problem.points
        cloud, scene = pts[lab == problem.query], pts[lab != problem.query]
        seen, (foot, ring) = (result.seen, result.footprint) if result.seen is not None else seen_for(problem)
        stand = seen.stand
        others = pts[(lab != problem.query) & (lab > 0)]
        raised = scene[scene[:, 2] > stand + s.above_support]
        # the carried object meets the objects' unseen backs too (taken HIDDEN_FAR further in +x)
        tree = cKDTree(np.concatenate([raised, with_unseen_back(others[others[:, 2] > stand + s.above_support])]))
        top = float(np.percentile(scene[:, 2], s.top_percentile))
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
            top,
            top + s.carry_clearance,
            cKDTree(scene),
            cKDTree(np.concatenate([raised, cloud])),
        )


@dataclass
class Motion:
    """A grasp and a placement the arm can execute together, with every waypoint and line."""

    delta: np.ndarray
    M: np.ndarray  # M(delta), 4x4
    grasp: Grasp
    entry: list  # joint waypoints from home to the pregrasp: [q_pre], or by way of above it (entry_path)
    waypoints: dict  # name -> joint configuration at the end of that line
    lines: dict  # name -> the straight line's joint waypoints ("approach", "lift", ..., "depart")
    home_line: list  # from the depart pose straight to above home

    @property
    def q_pre(self) -> np.ndarray:
        return self.entry[-1]


def straight_line(ik, q0, X0, X1, s: MotionSettings = MOTION):
    """Joint waypoints that move the TCP from X0 (at q0) to X1 along a straight line (orientation
    interpolated), every s.line_step, ending at X1; None when a point on the line cannot be reached."""
    n = max(1, int(np.ceil(np.linalg.norm(X1[:3, 3] - X0[:3, 3]) / s.line_step)))
    slerp = Slerp([0, 1], Rotation.from_matrix([X0[:3, :3], X1[:3, :3]]))
    out, q = [], q0
    for u in np.linspace(0, 1, n + 1)[1:]:
        X = np.eye(4)
        X[:3, :3] = slerp(u).as_matrix()
        X[:3, 3] = (1 - u) * X0[:3, 3] + u * X1[:3, 3]
        r = ik.solve(X, q)
        if not r.ok:
            return None
        out.append(r.q)
        q = r.q
    return out


def heights(top, bottom, step):
    """Heights from top down to bottom (both included), step apart: the fallbacks for a high waypoint."""
    return [top] if top <= bottom else list(np.arange(top, bottom, -step)) + [bottom]


def _at(X, z=None, dz=0.0):
    """X with its origin at height z (or its own), raised by dz."""
    X = X.copy()
    X[2, 3] = (X[2, 3] if z is None else z) + dz
    return X


def place_lines(ik, g: Grasp, approach, M, tcp_carry_z, s: MotionSettings = MOTION):
    """Waypoints (grasp, lift, carry, standoff, release, retreat, depart) and the straight-line moves
    that end at them, for grasp g (reached by the line `approach` from its pregrasp) and placement
    motion M, or None when any of them is out of reach.  The TCP carries the object at height
    tcp_carry_z, clear of the scene; where the arm cannot lift (or carry) that high at the object's
    spot (far from the base), the highest height it reaches is used, down to s.lift_min above the
    grasp (s.standoff above the placement); the carry line then climbs on its way."""
    X_WGplace = M @ g.X_WG
    X_standoff, X_release = _at(X_WGplace, dz=s.standoff), _at(X_WGplace, dz=s.release)
    X_retreat = X_release.copy()
    X_retreat[:3, 3] -= s.pregrasp * X_release[:3, 2]  # back out along the approach
    z_grasp, z_place = g.X_WG[2, 3], X_WGplace[2, 3]
    lifts = [_at(g.X_WG, z) for z in heights(max(tcp_carry_z, z_grasp + s.lift), z_grasp + s.lift_min, s.height_step)]
    carries = [
        _at(X_WGplace, z) for z in heights(max(tcp_carry_z, z_place + s.standoff), z_place + s.standoff, s.height_step)
    ]
    departs = [_at(X_retreat, z) for z in heights(max(tcp_carry_z, X_retreat[2, 3]), X_retreat[2, 3], s.height_step)]
    # every move near the scene follows a straight line of the TCP, not a joint-space arc;
    # each line starts where the previous one ended, and its last point is the waypoint
    lines = {"approach": approach}
    q, X0 = approach[-1], g.X_WG
    stages = (("lift", lifts), ("carry", carries), ("standoff", [X_standoff]), ("release", [X_release]))
    for name, targets in stages + (("retreat", [X_retreat]), ("depart", departs)):
        found = _first_line(ik, q, X0, targets, s)
        if found is None:
            return None
        lines[name], X1 = found
        q, X0 = lines[name][-1], X1
    waypoints = {("grasp" if name == "approach" else name): line[-1] for name, line in lines.items()}
    return waypoints, lines


def _first_line(ik, q, X0, targets, s: MotionSettings):
    """The straight line from X0 (at q) to the first of the targets it reaches: (line, target) or None."""
    for X1 in targets:
        line = straight_line(ik, q, X0, X1, s)
        if line is not None:
            return line, X1
    return None


def home_path(ik, q_depart, q_home, s: MotionSettings = MOTION):
    """From the depart pose: a straight line to above home keeping the hand's orientation (where the
    arm can), then the joint-space move home. Returns the line and joint samples of that last move,
    which is checked against the scene: an arc from a low, folded pose (a rim grasp's hand is turned
    ~170 degrees from home's) can sweep the hand down through what it just placed."""
    X_dep = ik.fk(q_depart)
    X_mid = X_dep.copy()
    X_mid[:3, 3] = ik.fk(q_home)[:3, 3]
    line = straight_line(ik, q_depart, X_dep, X_mid, s) or []
    start = line[-1] if line else q_depart
    return line, list(np.linspace(start, q_home, s.home_samples))


def entry_path(ik, view: ArmView, g: Grasp, q_pre, q_home, arm_hand, s: MotionSettings = MOTION):
    """Joint waypoints from home to the pregrasp that clear the scene with the arm and hand, and the
    object itself with the hand, ending at the pregrasp: the joint-space move straight there, or,
    where that passes through them, a joint-space move to s.entry_above above the highest point in
    view, over the pregrasp, and a straight line down to it. None where neither clears."""

    def clear(waypoints, arm_at):  # the hand along the joint-space path through waypoints, the arm at arm_at
        return arm_hand.clear(arm_at, view.raised) and hand_clear_along(ik, waypoints, g.width, view.way_in_tree, s)

    if clear([q_home, q_pre], np.linspace(q_home, q_pre, s.home_samples)):
        return [q_pre]
    X_pre = g.pregrasp()
    X_up = X_pre.copy()
    X_up[2, 3] = max(X_pre[2, 3], view.top + s.entry_above)
    up = ik.solve_any(X_up, q_home)
    if not up.ok or not clear([q_home, up.q], np.linspace(q_home, up.q, s.home_samples)):
        return None
    down = straight_line(ik, up.q, X_up, X_pre, s)
    return [up.q] + down if down is not None and clear([up.q] + down, down) else None


def reachable_grasps(ik, view: ArmView, grasps, q_home, arm, arm_hand, limit=None, s: MotionSettings = MOTION):
    """The grasps (grasp.ranked_grasps) with a way from home to the pregrasp that clears the scene
    with the arm and hand (entry_path), and whose straight line in clears it with the hand all along
    and with the forearm: (grasp, entry, approach line) each, the first `limit` of them."""
    out = []
    for g, q_pre, _ in grasps:
        if limit is not None and len(out) >= limit:
            break
        entry = entry_path(ik, view, g, q_pre, q_home, arm_hand, s)
        approach = straight_line(ik, entry[-1], g.pregrasp(), g.X_WG, s) if entry is not None else None
        if approach is None or not hand_clear_along(ik, approach, g.width, view.scene_tree, s):
            continue
        if arm.clear(approach, view.raised):
            out.append((g, entry, approach))
    return out


def first_motion(ik, view: ArmView, grasps, order, q_home, arm, arm_hand, s: MotionSettings = MOTION):
    """The first placement of `order` (delta, rank, turn) with a grasp that the hand, the carried
    object and the arm all execute clear of the scene: (Motion, rank, turn, counts), where counts
    tallies the refusals by cause (and None for the motion when none is found)."""
    counts = {"tried": 0, "hand": 0, "arm": 0, "carry": 0}
    for delta, rank, turn in order:
        counts["tried"] += 1
        M = motion(delta, view.cloud.mean(0), view.o_j)
        after = np.concatenate([view.scene, view.cloud @ M[:3, :3].T + M[:3, 3]])  # the object stands there after
        for g, entry, approach in grasps:
            if not hand_clear(M @ g.X_WG, g.width, view.scene, s):
                counts["hand"] += 1
                continue
            found = place_lines(ik, g, approach, M, view.carry_bottom + g.X_WG[2, 3] - view.stand, s)
            if found is None:
                continue
            waypoints, lines = found
            if not carried_clear(ik, lines["carry"], g.X_WG, view.carried, view.raised_tree, s=s):
                counts["carry"] += 1  # the object in the hand would hit the scene on its way
                continue
            if not arm.clear(lines["standoff"] + lines["release"], view.scene):
                counts["arm"] += 1  # the forearm would hit the scene on the way down
                continue
            home_line, arc = home_path(ik, waypoints["depart"], q_home, s)
            if not arm_hand.clear(arc, after):
                counts["arm"] += 1  # ... or on the way home
                continue
            return Motion(delta, M, g, entry, waypoints, lines, home_line), rank, turn, counts
    return None, -1, 0.0, counts
