"""Pick and place executed by the Panda in MuJoCo: the actuators track ruckig trajectories
between placo IK waypoints; the fingers close on the object and hold it by friction alone;
the object is released 2 cm above its planned pose and left to settle.  Outcomes are measured.

waypoints: observe -> home -> pregrasp -> grasp | close | lift -> carry (above the placement, clear
of the scene) -> standoff (10 cm above the placement) -> release (2 cm above, paper) | open |
retreat -> depart (straight up to the carry height) -> home.  From pregrasp to depart the TCP
moves along straight lines, and then, where the arm can, straight to above home.  A grasp is used
only if the joint-space move from home to its pregrasp and the forearm on the line in clear the
scene's points.  A grasp and a placement are used together only if the object in the hand clears
the scene on the carry, the hand at the standoff and release poses and the forearm on the way down
clear it, and the last, joint-space move home clears the scene and the placed object (arm_check.py).
Placements that keep a margin from the other objects are tried first (the grasp is not exact),
each lowered or raised so that the object's true bottom rests on the surface seen under it
(support.py: the camera may not see an object's lowest part).
"""
import itertools
from dataclasses import dataclass, field

import mujoco
import numpy as np
import torch
from scipy.spatial import Delaunay, cKDTree

from . import config as C
from . import grasp as G
from . import predicates as P
from . import support as S
from .arm_check import ArmChecker
from .trajectory import chain

OPEN, CLOSED = 0.04, -C.GRIP_SQUEEZE   # finger targets: fully open; past contact, so the grip force is ~ constant


@dataclass
class Execution:
    planned: bool = True
    grasped: bool = False
    placed: bool = False
    reason: str = ""
    grasp: object = None
    delta: object = None                             # the placement executed (the plan's best, or the next reachable)
    waypoints: dict = field(default_factory=dict)
    frames: list = field(default_factory=list)      # qpos snapshots for the viewer
    moved: float = float("nan")                      # distance of the settled object from its planned pose
    goal_holds: bool = False
    rank: int = -1                                   # the executed placement's place in the planner's ranking
    clearance: float = float("nan")                  # its clearance from the other objects' points (m) ...
    slack: float = float("nan")                      # ... and the goal's slack on the clouds (m), at its executed height
    turn: float = 0.0                                # how far (rad) it was turned from the planned yaw (turned_placements)


def placement_motion(delta, o_i, o_j):
    """The rigid motion M(delta) as a 4x4: p -> R_z(dyaw)(p - o_i) + o_j + delta_xyz."""
    c, s = np.cos(delta[3]), np.sin(delta[3])
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = np.asarray(o_j) + np.asarray(delta[:3]) - R @ np.asarray(o_i)
    return M


def straight_line(ik, q0, T0, T1, step=C.LINE_STEP):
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


def _heights(top, bottom, step=C.HEIGHT_STEP):
    """Heights from top down to bottom (both included), step apart: the fallbacks for a high waypoint."""
    return [top] if top <= bottom else list(np.arange(top, bottom, -step)) + [bottom]


def with_unseen_back(points, far=C.HIDDEN_FAR):
    """A cloud with its far side filled in: the points again, far and far / 2 further from the camera
    in x (it looks along +x and does not see an object's back; goal_slack allows for it the same way)."""
    return np.concatenate([points + [d, 0.0, 0.0] for d in (0.0, far / 2, far)]) if len(points) else points


def carried_clear(ik, qs, g, cloud, obstacles, margin=C.CARRY_MARGIN):
    """The object held by grasp g (its cloud as seen), carried along the joint path qs, keeps `margin`
    from the obstacle points (an array, or a cKDTree of them built once for many calls) and holds none
    inside its cloud's convex hull, at every configuration (a few points allowed for sensor noise).
    The hull matters: the cloud is the object's surface, so an edge that cuts into the carried object
    can lie more than `margin` from every point of it (Table 3's juice carton 70352 caught the large
    box's top edge 8 mm deep and toppled)."""
    tree = obstacles if isinstance(obstacles, cKDTree) else cKDTree(np.asarray(obstacles).reshape(-1, 3))
    if tree.n == 0:
        return True
    inv = np.linalg.inv(g.T)
    in_hand = cloud @ inv[:3, :3].T + inv[:3, 3]                      # the object in the TCP frame
    hull, mid = Delaunay(in_hand), in_hand.mean(0)
    radius = float(np.linalg.norm(in_hand - mid, axis=1).max())
    for q in qs:
        T = ik.fk(q)
        d, _ = tree.query(in_hand @ T[:3, :3].T + T[:3, 3], distance_upper_bound=margin)
        near = int(np.isfinite(d).sum())
        close = tree.query_ball_point(T[:3, :3] @ mid + T[:3, 3], radius)   # obstacle points that may lie inside
        if close:
            local = (tree.data[close] - T[:3, 3]) @ T[:3, :3]                # into the TCP frame
            near += int((hull.find_simplex(local) >= 0).sum())
        if near > C.PLACE_CLEAR:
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
    T_standoff, T_release = at(T_place, dz=C.STANDOFF), at(T_place, dz=C.RELEASE)
    T_retreat = T_release.copy()
    T_retreat[:3, 3] -= C.PREGRASP * T_release[:3, 2]     # back out along the approach
    # every move near the scene follows a straight line of the TCP, not a joint-space arc;
    # each line starts where the previous one ended, and its last point is the waypoint
    lines = {"approach": approach}
    q = approach[-1]
    lifts = [at(g.T, z) for z in _heights(max(carry_z, g.T[2, 3] + C.LIFT), g.T[2, 3] + C.LIFT_MIN)]
    carries = [at(T_place, z) for z in _heights(max(carry_z, T_place[2, 3] + C.STANDOFF), T_place[2, 3] + C.STANDOFF)]
    departs = [at(T_retreat, z) for z in _heights(max(carry_z, T_retreat[2, 3]), T_retreat[2, 3])]
    T0 = g.T
    for name, targets in (("lift", lifts), ("carry", carries), ("standoff", [T_standoff]),
                          ("release", [T_release]), ("retreat", [T_retreat]), ("depart", departs)):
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
    return line, list(np.linspace(start, q_home, C.HOME_SAMPLES))


def hand_clear(T_place, width, scene):
    """The gripper (fingers, hand, wrist) at the standoff and release poses above a placement holds
    no scene points, a few for sensor noise: the hand must not come down on the anchor or a neighbour."""
    for dz in (C.STANDOFF, C.RELEASE):
        T = T_place.copy()
        T[2, 3] += dz
        if G.count_collisions(T, width, scene) > C.PLACE_CLEAR:
            return False
    return True


def clearance(placed, others, walls=None):
    """Smallest horizontal distance from the placed query cloud to the other objects' points that rise
    above its bottom (inf if none). Horizontal, because the camera sees the tops and fronts of things:
    a box's top face marks its footprint, while its back face is hidden. walls: the kitchen's points
    (label 0), of which those rising WALL_ABOVE above the placed bottom count too (session 14: Table 3's
    juice carton 170352 was set 6 mm from the large box, shifted in the hand onto its top edge, and fell)."""
    bottom = placed[:, 2].min()
    near = [others[others[:, 2] > bottom + C.MARGIN_ABOVE]]
    if walls is not None:
        near.append(walls[walls[:, 2] > bottom + C.WALL_ABOVE])
    near = np.concatenate(near)
    if len(near) == 0:
        return float("inf")
    return float(cKDTree(near[:, :2]).query(placed[:, :2], k=1)[0].min())


def goal_slack(placed, anchor, goal, grow=0.0, far=C.HIDDEN_FAR, side=C.HIDDEN_SIDE):
    """How far (m) the placed cloud's box clears the anchor cloud's box along each directional goal's
    axis (the ground-truth rule asks for a gap there), the smallest over the goal; inf if none is
    directional. A cloud's box misses the faces turned away from the camera, so each box is taken
    `far` further on its far side (+x: the camera looks along +x), and `side` further on the side
    facing away from the camera in y: "behind" must clear the anchor's unseen back, "in front of"
    the query's (far=side=0: the boxes as seen). grow: the placed box is taken this much wider on
    every side (a turned object's unseen side may face any way)."""
    def box(x, g):
        lo, hi = x.min(0) - g, x.max(0) + g
        hi[0] += far
        if (lo[1] + hi[1]) / 2 < C.CAMERA_POS[1]:
            lo[1] -= side
        else:
            hi[1] += side
        return lo, hi
    (lo_i, hi_i), (lo_j, hi_j) = box(placed, grow), box(anchor, 0.0)
    gaps = {"left_of": lo_i[1] - hi_j[1], "right_of": lo_j[1] - hi_i[1],
            "in_front_of": lo_j[0] - hi_i[0], "behind": lo_i[0] - hi_j[0]}
    return min([float(gaps[p]) for p in goal if p in gaps], default=float("inf"))


def by_margin(deltas, cloud, others, o_j, goal, anchor, split=False, walls=None):
    """The planner's placements in three groups: first those keeping C.PLACE_MARGIN from the other
    objects (and the kitchen's walls, see clearance) with the goal holding by that much on the clouds
    (goal_slack); then those where only the goal holds by that much (both in the planner's order);
    then the rest, the largest slack first. The object shifts in the hand by up to ~1 cm as the
    fingers close, so a placement touching the anchor can catch it on the way down, and one at the
    edge of "right of" can end past it; the second is the surer failure, so the goal's slack counts
    first. Placements whose boxes, as seen,
    overlap the anchor's along the goal's axis (the goal's rule fails on the clouds themselves,
    goal_slack with far=side=0 below 0) are left out: executing one is a planned failure (session 13:
    Table 3's pitcher 170702 was set down so, from the planner's first placement, with the goal false).
    Goals that ask for contact keep the order. split: return the three groups instead of one list."""
    if any(p in C.CONTACT_PREDICATES for p in goal):
        return (list(deltas), [], []) if split else list(deltas)
    placed = [cloud @ M[:3, :3].T + M[:3, 3] for M in (placement_motion(d, cloud.mean(0), o_j) for d in deltas)]
    slack = [goal_slack(x, anchor, goal) for x in placed]
    fails = [goal_slack(x, anchor, goal, far=0.0, side=0.0) < 0 for x in placed]
    clear = [clearance(x, others, walls) >= C.PLACE_MARGIN for x in placed]
    group = [0 if s >= C.PLACE_MARGIN and c else 1 if s >= C.PLACE_MARGIN else 2 for s, c in zip(slack, clear)]
    rest = sorted((k for k, g in enumerate(group) if g == 2 and not fails[k]), key=lambda k: -slack[k])
    groups = [[d for d, k in zip(deltas, group) if k == g] for g in (0, 1)] + [[deltas[k] for k in rest]]
    return groups if split else [d for g in groups for d in g]


def turned(delta, angle):
    """delta with the object turned `angle` (rad) further about its vertical axis."""
    out = np.array(delta, dtype=float)
    out[3] = np.arctan2(np.sin(out[3] + angle), np.cos(out[3] + angle))
    return out


def turned_placements(deltas, cloud, others, o_j, goal, anchor, seen, foot, ring, hidden, walls=None):
    """Yields (delta, k, angle): the planner's placements (k: rank) turned by each of C.PLACE_TURNS,
    set on the surface seen there, that still hold a directional goal with C.PLACE_MARGIN to spare,
    keep that margin from the other objects (and walls) and stand on what the camera saw (one batched
    support check). The cloud is one view, so its unseen side (C.HIDDEN_FAR) is allowed for on every side.
    Tried when the hand or arm cannot reach any placement as planned: a side grasp behind a tall
    object may reach it turned. Nothing is computed until the first one is asked for."""
    from .transform import place
    if any(p in C.CONTACT_PREDICATES for p in goal):
        return
    o_i = cloud.mean(0)
    rows = []
    for k, d in enumerate(deltas):
        for angle in C.PLACE_TURNS:
            dt = S.on_surface(seen, turned(d, angle), foot, o_i, o_j, hidden)
            M = placement_motion(dt, o_i, o_j)
            x = cloud @ M[:3, :3].T + M[:3, 3]
            if goal_slack(x, anchor, goal, grow=C.HIDDEN_FAR) >= C.PLACE_MARGIN and \
                    clearance(x, others, walls) >= C.PLACE_MARGIN + C.HIDDEN_FAR:
                rows.append((dt, k, angle))
    if not rows:
        return
    t = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)
    batch = t(np.stack([r[0] for r in rows]))
    ok = S.supported(seen, *(place(t(f), t(o_j), batch, o_i=t(o_i)) for f in (foot, ring)))
    yield from (r for r, good in zip(rows, ok.tolist()) if good)


def _run(world, q_traj, finger, ex, record=True):
    """Track a joint trajectory; the finger command moves toward `finger` at FINGER_SPEED."""
    step = C.FINGER_SPEED * C.TIMESTEP
    for n, q in enumerate(q_traj):
        world.data.ctrl[:7] = q
        world.data.ctrl[7:9] += np.clip(finger - world.data.ctrl[7:9], -step, step)
        mujoco.mj_step(world.model, world.data)
        if record and n % C.FRAME_EVERY == 0:
            ex.frames.append(world.data.qpos.copy())


def _tcp(world):
    return world.data.site_xpos[world.model.site("panda/tcp").id].copy()


def _hold(world, finger, seconds, ex):
    q = world.data.ctrl[:7].copy()
    _run(world, np.repeat(q[None], int(seconds / C.TIMESTEP), 0), finger, ex)


def pick_and_place(world, problem, result, ik, goal=None):
    """Execute a planned placement (planner result) of problem.query; measure grasp and placement."""
    ex = Execution()
    goal = goal or problem.goal
    lab = problem.labels
    cloud = problem.points[lab == problem.query]
    scene = problem.points[lab != problem.query]
    q_obs = world.data.qpos[world.arm_qpos].copy()
    q_home = np.array(C.PANDA_HOME)
    # the surface it stands on: the camera may not see its lowest part (a nearer object hides it)
    support = S.standing_height(problem.points, lab, problem.query)
    grasps = G.plan_grasps(cloud, scene, ik, q_home, support_z=support)
    if not grasps:
        ex.planned, ex.reason = False, "no collision-free reachable grasp"
        return ex
    # carry the object with its bottom C.CARRY_CLEARANCE above the highest thing in view
    carry_z = np.percentile(scene[:, 2], 99.9) + C.CARRY_CLEARANCE
    arm, arm_hand = ArmChecker(world), ArmChecker(world, C.CHECK_LINKS + ("panda_link7",))
    raised = scene[scene[:, 2] > support + C.ABOVE_SUPPORT]       # obstacles, the support itself left out
    others = problem.points[(lab != problem.query) & (lab > 0)]    # the other objects (0: counter, kitchen)
    walls = problem.points[lab == 0]                                 # the kitchen, for clearance()
    # for the carried object: its own and the objects' unseen backs too (taken up to HIDDEN_FAR further
    # in +x, away from the camera; Table 3's mustard bottle 570602 caught a juice carton's back on the carry)
    raised_tree = cKDTree(np.concatenate([raised, with_unseen_back(others[others[:, 2] > support + C.ABOVE_SUPPORT])]))
    carried = with_unseen_back(cloud)
    # the joint-space move from home to the pregrasp must not sweep the arm or hand through the scene,
    # nor the forearm on the straight line in to the grasp (the hand's boxes were checked there)
    reachable = []
    for g, q_pre, _ in grasps:
        approach = straight_line(ik, q_pre, g.pregrasp(), g.T)
        if approach is not None and arm_hand.clear(np.linspace(q_home, q_pre, C.HOME_SAMPLES), raised) \
                and arm.clear(approach, raised):
            reachable.append((g, q_pre, approach))
    grasps = reachable
    if not grasps:
        ex.planned, ex.reason = False, "no grasp whose approach from home is reachable and clears the scene"
        return ex
    chosen, blocked, arm_blocked, carry_blocked, tried = None, 0, 0, 0, 0
    anchor = problem.points[lab == problem.anchor]
    seen = S.SeenScene.from_cloud(problem.points, lab, problem.query, problem.camera, stand=support)
    foot, ring = S.footprint(cloud)
    hidden = cloud[:, 2].min() - support
    ranked = result.ranked(C.PLACE_TRIES)
    rank_of = lambda d: next(k for k, x in enumerate(ranked) if x is d)
    sure, close, rest = by_margin(ranked, cloud, others, result.o_j, goal, anchor, split=True, walls=walls)
    # as planned where the goal and the clearance have their margins; else turned so that they still
    # have them (lazily: only if none of the first is reachable); then the others as planned
    # each set on the surface seen there: the planner's height is only as sharp as f (turned_placements does the same)
    as_planned = lambda ds: ((S.on_surface(seen, d, foot, cloud.mean(0), result.o_j, hidden), rank_of(d), 0.0) for d in ds)
    order = itertools.chain(as_planned(sure),
                            turned_placements(ranked, cloud, others, result.o_j, goal, anchor, seen, foot, ring, hidden,
                                              walls),
                            as_planned(close + rest))
    for delta, rank, turn in order:
        tried += 1
        M = placement_motion(delta, cloud.mean(0), result.o_j)
        after = np.concatenate([scene, cloud @ M[:3, :3].T + M[:3, 3]])   # after the release the object stands there
        for g, q_pre, approach in grasps:
            if not hand_clear(M @ g.T, g.width, scene):
                blocked += 1
                continue
            motion = _motion(ik, g, approach, M, carry_z + g.T[2, 3] - support)
            if motion is None:
                continue
            sol, lines = motion
            if not carried_clear(ik, lines["carry"], g, carried, raised_tree):
                carry_blocked += 1                      # the object in the hand would hit the scene on its way
                continue
            if not arm.clear(lines["standoff"] + lines["release"], scene):
                arm_blocked += 1                        # the forearm would hit the scene on the way down
                continue
            home_line, arc = home_path(ik, sol["depart"], q_home)
            if not arm_hand.clear(arc, after):
                arm_blocked += 1                        # ... or on the way home
                continue
            chosen = (delta, M, g, q_pre, sol, lines, home_line)
            placed = cloud @ M[:3, :3].T + M[:3, 3]
            ex.rank, ex.turn, ex.clearance, ex.slack = rank, turn, clearance(placed, others, walls), goal_slack(placed, anchor, goal)
            break
        if chosen is not None:
            break
    if chosen is None and not tried:
        ex.planned, ex.reason = False, "the goal fails on the clouds at every placement the planner found"
        return ex
    if chosen is None:
        ex.planned = False
        ex.reason = "placement pose unreachable for every grasp" + (
            f" (the hand would hit the scene for {blocked} grasp-placement pairs)" if blocked else "") + (
            f" (the arm would hit the scene for {arm_blocked})" if arm_blocked else "") + (
            f" (the carried object would hit the scene for {carry_blocked})" if carry_blocked else "")
        return ex
    ex.delta, M, g, q_pre, sol, lines, home_line = chosen
    ex.grasp = g
    ex.waypoints = {"observe": q_obs, "home": q_home, "pregrasp": q_pre, **sol}
    b = world.body_ids[problem.query - 1]
    com0 = world.data.xipos[b].copy()
    z0 = com0[2]
    # --- pick
    world.data.ctrl[7:9] = OPEN
    _run(world, chain([q_obs, q_home, q_pre] + lines["approach"]).q, OPEN, ex)
    _hold(world, CLOSED, C.CLOSE_TIME, ex)                         # close the fingers
    tcp0 = _tcp(world)
    _run(world, chain([sol["grasp"]] + lines["lift"]).q, CLOSED, ex)
    tcp1, com1 = _tcp(world), world.data.xipos[b].copy()
    lift = ik.fk(sol["lift"])[2, 3] - ik.fk(sol["grasp"])[2, 3]        # the planned lift, LIFT_MIN or more
    # lifted with the hand: it rose at least half the lift, and it moved as the hand did (within 3 cm)
    ex.grasped = bool(com1[2] - z0 > 0.5 * lift and np.linalg.norm((com1 - com0) - (tcp1 - tcp0)) < 0.03)
    if not ex.grasped:
        ex.reason = "the object was not lifted with the hand"
        _run(world, chain([sol["lift"], q_home]).q, OPEN, ex)
        return ex
    # --- place
    _run(world, chain([sol["lift"]] + lines["carry"] + lines["standoff"] + lines["release"]).q, CLOSED, ex)
    world.data.ctrl[7:9] = world.data.qpos[world.finger_qpos]     # release the squeeze at once (a gripper's
    _hold(world, OPEN, 0.8, ex)                                  # stop), then open: 2 cm above the pose
    _run(world, chain([sol["release"]] + lines["retreat"] + lines["depart"] + home_line + [q_home]).q, OPEN, ex)
    _hold(world, OPEN, C.EVAL_SETTLE_STEPS * C.TIMESTEP, ex)     # let it settle
    mujoco.mj_forward(world.model, world.data)
    truth = P.ground_truth(world, [(problem.query, problem.anchor)])[0]
    ex.goal_holds = bool(all(truth[P.INDEX[p]] for p in goal))
    target = M[:3, :3] @ com0 + M[:3, 3]            # where the planned motion puts the centre of mass
    ex.moved = float(np.linalg.norm(world.data.xipos[b] - target))
    ex.placed = ex.goal_holds and ex.moved < C.STABLE_DIST
    ex.reason = "ok" if ex.placed else ("goal does not hold after settling" if not ex.goal_holds else
                                       "the object ended more than 5 cm from its planned pose")
    return ex

