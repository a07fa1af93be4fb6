import numpy as np
import pytest
from scipy.spatial import cKDTree

from toolkit import config as C
from toolkit.planning.planner import PlanResult, Problem
from toolkit.robot import ik as IKm
from toolkit.robot import trajectory
from toolkit.robot.execute import PANDA_HOME, pick_and_place
from toolkit.world import panda
from toolkit.world.scene import PANDA_OBSERVE

SEQUENCE_TASK = 0  # a two-step task (world.goal_tasks) the shipped models carry out


@pytest.fixture(scope="module")
def ik():
    return IKm.IK()


def test_ik_reaches_targets_within_5mm_3deg(ik):
    rng = np.random.default_rng(0)
    lim = panda.joint_limits()
    hits = 0
    for _ in range(10):
        q_true = rng.uniform(lim[:, 0] * 0.6, lim[:, 1] * 0.6)
        q_true[3] = rng.uniform(-2.5, -0.5)
        T = ik.fk(q_true)
        r = ik.solve(T, np.array(PANDA_HOME))
        if r.ok:
            hits += 1
            T2 = ik.fk(r.q)
            assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 0.005
            ang = np.arccos(np.clip((np.trace(T2[:3, :3].T @ T[:3, :3]) - 1) / 2, -1, 1))
            assert ang < np.deg2rad(3)
            assert np.all(r.q >= lim[:, 0] - 1e-6) and np.all(r.q <= lim[:, 1] + 1e-6)
    assert hits >= 7


def test_unreachable_target_is_reported(ik):
    T = np.eye(4)
    T[:3, 3] = (1.6, 0.0, 0.3)
    r = ik.solve(T, np.array(PANDA_HOME))
    assert not r.ok and r.q is None and r.pos_err > 0.1


def test_ruckig_respects_limits_and_reaches_target():
    goal = np.array(PANDA_HOME) + np.array([0.4, -0.3, 0.2, 0.3, -0.5, 0.2, 0.6])
    tr = trajectory.chain([np.array(PANDA_OBSERVE), np.array(PANDA_HOME), goal])
    v, a, j = tr.limits
    assert np.all(np.abs(tr.qd) <= v + 1e-6) and np.all(np.abs(tr.qdd) <= a + 1e-6)
    jerk = np.diff(tr.qdd, axis=0) / np.diff(tr.t)[:, None]
    assert np.all(np.abs(jerk) <= j * 1.05 + 1e-3)
    assert np.abs(tr.q[-1] - goal).max() < 1e-6
    assert np.abs(tr.qd[-1]).max() < 1e-6


def test_segments_are_straight_in_joint_space_and_the_arm_tracks_them():
    """A ruckig segment is phase-synchronised: every sample lies on the straight line in joint space
    between its ends (the line the collision checks sample). Executed in MuJoCo (execute._run, with
    the velocity feed-forward) the arm stays within 5 mrad of it on every joint throughout."""
    from helpers import two_box_world

    from toolkit.robot.execute import FRAME_EVERY, Execution, _run
    from toolkit.world import scene as S

    a, b = np.array(PANDA_HOME), np.array([1.07, 1.17, -0.29, -1.08, -1.07, 1.94, -0.22])  # a far side pregrasp
    tr = trajectory.chain([a, b])
    s = (tr.q - a) @ (b - a) / ((b - a) @ (b - a))
    assert np.abs(tr.q - (a + s[:, None] * (b - a))).max() < 1e-6 and np.all(np.diff(s) >= -1e-9)
    w = two_box_world((0.3, -0.4, 0.0), (0.35, -0.55, 0.0))  # out of the arm's way
    S.set_robot(w, a)
    ex = Execution()
    _run(w, tr, 0.04, ex)
    executed = np.array(ex.frames)[:, w.arm_qpos]
    assert len(executed) == len(tr.q[::FRAME_EVERY])
    assert np.abs(executed - tr.q[::FRAME_EVERY]).max() < 5e-3


def _box_problem():
    from helpers import two_box_world

    from toolkit.world import sensing

    w = two_box_world((0.5, 0.1, 0.0), (0.55, -0.15, 0.0), s1=(0.05, 0.05, 0.1))
    with sensing.Sensor(w) as s:
        obs = s.observe()
    return w, Problem(obs.points, obs.labels, 1, 2, ("left_of",), obs.camera)


def test_executed_grasp_lifts_a_box(ik):
    w, prob = _box_problem()
    cloud = prob.points[prob.labels == 1]
    o_j = prob.points[prob.labels == 2].mean(0)
    delta = np.r_[cloud.mean(0) - o_j + np.array([0.0, 0.05, 0.0]), 0.0]  # 5 cm further left
    ex = pick_and_place(w, prob, PlanResult(delta, "ok", 0, 1, 1, None, o_j=o_j, query_centroid=cloud.mean(0)), ik)
    assert ex.planned and ex.grasped, ex.reason
    assert ex.placed, ex.reason


def test_unreachable_placement_is_reported(ik):
    w, prob = _box_problem()
    cloud = prob.points[prob.labels == 1]
    o_j = prob.points[prob.labels == 2].mean(0)
    delta = np.array([0.30, 0.36, 0.0, 0.0])  # left of the anchor, 47 cm away, but 88 cm from the base: out of reach
    ex = pick_and_place(w, prob, PlanResult(delta, "ok", 0, 1, 1, None, o_j=o_j, query_centroid=cloud.mean(0)), ik)
    assert not ex.planned and "unreachable" in ex.reason


def test_top_grasps_on_a_bottle_hold_the_neck_not_the_shoulder():
    """The pads may not close on the widening shoulder: every top grasp on a bottle, seen from
    above like the camera sees it, has its fingertips within the neck."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    bottle = objects.make_held_out("sauce_bottle").mesh
    pts, faces = bottle.sample(6000, return_index=True)
    seen = pts[bottle.face_normals[faces][:, 2] > -0.2] + np.array([0.5, 0.0, 0.0])  # faces a top camera sees
    top_grasps = [g for g in G.candidates(seen, 0.0) if g.kind == "top"]
    assert top_grasps
    neck_bottom = 0.82 * bottle.bounds[1, 2]  # objects._bottle: the neck starts at 82% of the height
    for g in top_grasps:
        assert g.T[2, 3] + G.FINGER_PAD[1] > neck_bottom - 0.002 and g.width < 0.04
        assert np.allclose(g.T[:2, 3], [0.5, 0.0], atol=0.004)  # centred on the top face, not the cloud's mean


@pytest.mark.parametrize("yaw", [0.0, 2.0])
def test_rim_grasps_sit_on_the_mugs_rim_and_one_grasp_takes_its_handle(yaw):
    """A red mug seen from above, turned: the rim grasps, upright and leaning, lie on its rim (within
    3 mm of the wall's middle, though the handle pulls the top face's middle 1 cm off the axis), none
    where the handle sticks out, and one grasp closes across the handle, halfway out along it."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    mug = objects.make_held_out("red_mug").mesh
    pts, faces = mug.sample(20000, return_index=True, seed=0)
    seen = pts[mug.face_normals[faces][:, 2] > -0.2]  # faces a top camera sees
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    at = np.array([0.5, 0.1, 0.0])
    grasps = G.candidates(seen @ R.T + at, 0.0)
    handle_dir = R[:2, 0]  # objects._handle: the handle is on the mesh's +x side
    rim = [g for g in grasps if g.kind in ("rim", "tilted_rim")]
    assert sum(g.kind == "rim" for g in rim) >= 4
    leans = {round(np.degrees(np.arccos(-g.T[2, 2]))) for g in rim}
    assert {0, 20} <= leans <= {0, 20, 35}  # upright, and leaning as tilted top grasps do (grasp.TILTS)
    for g in rim:
        out = g.T[:2, 3] - at[:2]
        assert abs(np.linalg.norm(out) - (0.04 - 0.003)) < 0.003  # objects: radius 4 cm, wall 6 mm
        side = abs(handle_dir[0] * out[1] - handle_dir[1] * out[0])
        assert out @ handle_dir < 0 or side > 0.009 + 0.011  # the outer finger clears the 18 mm handle
    (h,) = [g for g in grasps if g.kind == "handle"]
    out = h.T[:2, 3] - at[:2]
    assert 0.045 < out @ handle_dir < 0.065 and abs(handle_dir[0] * out[1] - handle_dir[1] * out[0]) < 0.004
    assert abs(h.T[:2, 1] @ handle_dir) < 0.05 and h.width < 0.03  # closing across the handle


def test_straight_line_keeps_the_tcp_on_the_segment(ik):
    from toolkit.robot.execute import straight_line

    T0 = ik.fk(np.array(PANDA_HOME))
    T1 = T0.copy()
    T1[:3, 3] += (0.15, -0.10, -0.20)  # 27 cm down and across, same orientation
    line = straight_line(ik, np.array(PANDA_HOME), T0, T1)
    assert line is not None and len(line) >= 10
    a, b = T0[:3, 3], T1[:3, 3]
    for q in line:
        p = ik.fk(q)[:3, 3]
        s = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        assert np.linalg.norm(p - (a + s * (b - a))) < 0.005  # on the segment
    assert np.linalg.norm(ik.fk(line[-1])[:3, 3] - b) < 0.005  # and ends at T1
    far = T0.copy()
    far[:3, 3] = (1.6, 0.0, 0.3)
    assert straight_line(ik, np.array(PANDA_HOME), T0, far) is None  # out of reach on the way: None


def test_the_hand_must_clear_the_scene_above_a_placement():
    """hand_clear: a top grasp 8 cm from a tall box's face passes with the hand's long side (its
    closing direction) along the face, and fails with it pointing at the face (the hand is 21 cm long)."""
    from toolkit.robot.execute import hand_clear
    from toolkit.robot.grasp import _frame

    g = np.random.default_rng(0)
    wall = np.c_[g.uniform(0.58, 0.62, 3000), g.uniform(-0.1, 0.1, 3000), g.uniform(0.0, 0.3, 3000)]
    counter = np.c_[g.uniform(0.3, 0.7, 3000), g.uniform(-0.3, 0.3, 3000), np.zeros(3000)]
    scene = np.concatenate([wall, counter])
    down = np.array([0, 0, -1.0])
    along = _frame(down, np.array([0, 1.0, 0]), np.array([0.5, 0.0, 0.05]))  # closing along the face
    toward = _frame(down, np.array([1.0, 0, 0]), np.array([0.5, 0.0, 0.05]))  # closing toward the face
    assert hand_clear(along, 0.04, scene)
    assert not hand_clear(toward, 0.04, scene)
    far = toward.copy()
    far[0, 3] = 0.4  # 18 cm from the face: clear
    assert hand_clear(far, 0.04, scene)


def test_placements_clear_of_the_other_objects_are_tried_first():
    """by_margin: a placement touching the anchor goes after one 3 cm from it, and a goal asking for
    contact keeps the planner's order."""
    from toolkit.robot.placements import PLACE_MARGIN, by_margin, clearance

    g = np.random.default_rng(1)
    cloud = g.uniform(-0.02, 0.02, (200, 3)) + [0.5, 0.3, 0.05]  # a 4 cm cube, centre o_i
    anchor = g.uniform(-0.03, 0.03, (300, 3)) + [0.5, 0.0, 0.05]  # a 6 cm cube at the origin of delta
    o_j = anchor.mean(0)
    touching = np.array([0.0, 0.05, 0.0, 0.0])  # faces 0 cm apart
    spaced = np.array([0.0, 0.08, 0.0, 0.0])  # faces 3 cm apart
    moved = cloud - cloud.mean(0) + o_j + touching[:3]
    assert clearance(moved, anchor) < PLACE_MARGIN
    assert [tuple(d) for d in by_margin([touching, spaced], cloud, anchor, o_j, ["left_of"], anchor)] == [
        tuple(spaced),
        tuple(touching),
    ]
    assert [tuple(d) for d in by_margin([touching, spaced], cloud, anchor, o_j, ["touching"], anchor)] == [
        tuple(touching),
        tuple(spaced),
    ]


def test_placements_near_a_kitchen_wall_go_after_those_clear_of_it():
    """clearance with walls: a placement 6 mm from the large box's side goes after one 3 cm from it;
    the counter it stands on does not count, even under a placement 3 cm too low (the planner's
    height error); without walls the order is the planner's."""
    from toolkit.robot.placements import by_margin, clearance

    g = np.random.default_rng(4)
    cloud = g.uniform(-0.02, 0.02, (200, 3)) + [0.5, 0.3, 0.02]  # a 4 cm cube on the counter
    anchor = g.uniform(-0.03, 0.03, (300, 3)) + [0.3, 0.0, 0.03]
    o_j = anchor.mean(0)
    counter = np.c_[g.uniform(0.0, 1.0, 4000), g.uniform(-0.6, 0.6, 4000), np.zeros(4000)]
    side = np.c_[np.full(500, 0.6), g.uniform(-0.1, 0.1, 500), g.uniform(0.0, 0.2, 500)]  # the box's face x = 0.6
    walls = np.concatenate([counter, side])
    at = lambda x: np.array([x - o_j[0], 0.05 - o_j[1], 0.0, 0.0])  # the cube's centre to (x, 0.05)
    near, clear = at(0.574), at(0.55)  # its face 6 mm / 3 cm from the box
    moved = lambda d: cloud - cloud.mean(0) + o_j + d[:3]
    assert abs(clearance(moved(near), anchor, walls) - 0.006) < 0.002
    assert abs(clearance(moved(clear), anchor, walls) - 0.03) < 0.002
    low = moved(clear) - [0, 0, moved(clear)[:, 2].min() + 0.03]  # its bottom 3 cm under the counter
    assert abs(clearance(low, anchor, walls[:4000]) - clearance(low, anchor)) < 1e-9  # the counter is no wall
    assert [tuple(d) for d in by_margin([near, clear], cloud, anchor, o_j, ["behind"], anchor, walls=walls)] == [
        tuple(clear),
        tuple(near),
    ]
    assert [tuple(d) for d in by_margin([near, clear], cloud, anchor, o_j, ["behind"], anchor)] == [
        tuple(near),
        tuple(clear),
    ]


def test_placements_where_the_goal_fails_on_the_clouds_are_left_out():
    """by_margin with goal_slack: a placement 2 cm clear of the anchor but beside it diagonally, its
    box overlapping the anchor's in y by 1.5 cm (not "left of" on the clouds), is left out; one
    3 cm to the left is kept. The diagonal one's slack is negative, the other's 3 cm."""
    from toolkit.robot.placements import PLACE_MARGIN, by_margin, clearance, goal_slack

    g = np.random.default_rng(2)
    cloud = g.uniform(-0.02, 0.02, (200, 3)) + [0.5, 0.3, 0.05]
    anchor = g.uniform(-0.03, 0.03, (300, 3)) + [0.5, 0.0, 0.05]
    o_j = anchor.mean(0)
    diagonal, spaced = np.array([0.07, 0.035, 0.0, 0.0]), np.array([0.0, 0.08, 0.0, 0.0])
    placed = {k: cloud - cloud.mean(0) + o_j + d[:3] for k, d in (("diagonal", diagonal), ("spaced", spaced))}
    assert clearance(placed["diagonal"], anchor) >= PLACE_MARGIN
    assert (
        goal_slack(placed["diagonal"], anchor, ["left_of"])
        < 0
        < PLACE_MARGIN
        < goal_slack(placed["spaced"], anchor, ["left_of"])
    )
    assert goal_slack(placed["diagonal"], anchor, ["near"]) == float("inf")
    assert [tuple(d) for d in by_margin([diagonal, spaced], cloud, anchor, o_j, ["left_of"], anchor)] == [tuple(spaced)]
    assert [tuple(d) for d in by_margin([diagonal], cloud, anchor, o_j, ["left_of"], anchor)] == []


def test_goal_slack_counts_the_rules_range_and_diagonal():
    """The ground-truth "left of" also asks for the centres within DIRECTION_RANGE and |dy| >= |dx|:
    a cube 40 cm to the anchor's left keeps a slack of 10 cm (the range's), one 52 cm to its left
    has none, and one 20 cm left and 18 cm behind keeps only the diagonal's 1.4 cm."""
    from toolkit.robot.placements import goal_slack
    from toolkit.world.predicates import DIRECTION_RANGE

    g = np.random.default_rng(3)
    cube = g.uniform(-0.02, 0.02, (200, 3))
    anchor = cube + [0.5, 0.0, 0.02]
    at = lambda dx, dy: cube + [0.5 + dx, dy, 0.02]  # noqa: E731
    assert goal_slack(at(0.0, 0.40), anchor, ["left_of"]) == pytest.approx(DIRECTION_RANGE - 0.40, abs=0.01)
    assert goal_slack(at(0.0, 0.52), anchor, ["left_of"]) < 0
    assert goal_slack(at(0.18, 0.20), anchor, ["left_of"]) == pytest.approx(0.02 / np.sqrt(2), abs=0.005)


def test_arm_check_counts_scene_points_inside_the_forearm():
    """ArmChecker: points at link5's centre are inside it; the same points moved 40 cm above the arm
    are not; and a different configuration moves the link away from them."""
    from helpers import two_box_world

    from toolkit.robot.arm_check import ArmChecker

    w = two_box_world((0.5, 0.1, 0.0), (0.55, -0.15, 0.0))
    arm = ArmChecker(w)
    home = np.array(PANDA_HOME)
    arm.hits(home, np.zeros((1, 3)))
    g5 = next(g for g, *_ in arm.hulls if w.model.body(w.model.geom_bodyid[g]).name == "panda/panda_link5")
    centre = arm.data.geom_xpos[g5].copy()
    blob = centre + np.random.default_rng(0).uniform(-0.01, 0.01, (20, 3))
    assert arm.hits(home, blob) == 20
    assert arm.hits(home, blob + [0, 0, 0.4]) == 0
    turned = home.copy()
    turned[0] += 1.0  # the base joint swings the arm ~57 degrees
    assert arm.hits(turned, blob) == 0
    assert not arm.clear([home, turned], blob) and arm.clear([turned], blob)


def test_home_path_rises_to_above_home_with_the_hand_turned_as_it_was(ik):
    """home_path: a straight line to above home that keeps the hand's orientation, then joint samples
    ending at home."""
    from toolkit.robot.execute import HOME_SAMPLES, home_path

    home = np.array(PANDA_HOME)
    T = ik.fk(home)
    T[:3, 3] += (0.2, -0.15, -0.15)  # a lower pose out to the side, same orientation
    q = ik.solve(T, home).q
    line, arc = home_path(ik, q, home)
    assert line and np.allclose(arc[-1], home) and len(arc) == HOME_SAMPLES
    end = ik.fk(line[-1])
    assert np.linalg.norm(end[:3, 3] - ik.fk(home)[:3, 3]) < 0.005
    assert np.allclose(end[:3, :3], ik.fk(q)[:3, :3], atol=0.05)


@pytest.mark.parametrize("deg", [7, 20, 37])
def test_top_grasps_close_square_to_a_turned_cartons_faces(deg):
    """A 7 cm carton spans 7.9 cm across the fingers when turned 7.5 degrees from them, past the
    opening's limit; the top face's tightest rectangle gives the faces' directions, so a turned carton
    still gets top grasps, each closing within 2 degrees of a face's normal. (The fit is tight: 7 cm
    in a 7.2 cm limit. With unseeded samples, 1 cloud in 30 at 37 degrees got none; seeded here.)"""
    import trimesh

    from toolkit.robot import grasp as G
    from toolkit.world import objects

    carton = objects.make_held_out("juice_carton").mesh
    pts, faces = trimesh.sample.sample_surface(carton, 6000, seed=0)
    seen = pts[carton.face_normals[faces][:, 2] > -0.2]  # the faces a camera above sees
    th = np.deg2rad(deg)
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    tops = [g for g in G.candidates(seen @ R.T + np.array([0.5, 0.1, 0.0]), 0.0) if g.kind == "top"]
    assert tops
    for g in tops:
        off = (np.rad2deg(np.arctan2(g.T[1, 1], g.T[0, 1])) - deg) % 90
        assert min(off, 90 - off) < 2.0 and g.width < G.MAX_OPENING - 2 * G.MIN_MARGIN


def _seen_from_above(mesh, deg, at, n=6000):
    """Points on the faces of `mesh` a camera above sees, turned by `deg` about z and moved to `at`."""
    import trimesh

    pts, faces = trimesh.sample.sample_surface(mesh, n, seed=0)
    seen = pts[mesh.face_normals[faces][:, 2] > -0.2]
    th = np.deg2rad(deg)
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    return seen @ R.T + np.asarray(at, float)


def test_top_grasps_on_a_long_box_never_close_across_its_faces_at_a_slant():
    """A 12 x 4.5 cm macaroni box turned 30 degrees: a closing line at a slant spans less than the
    opening but would meet the box's edges, so every top, tilted and side grasp closes within
    10 degrees of square to a face; a round can keeps the 12 fixed closing angles."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 30, (0.5, 0.1, 0.0))
    kept = [g for g in G.candidates(box, 0.0) if g.kind in ("top", "tilted", "side")]
    assert kept
    for g in kept:
        off = (np.rad2deg(np.arctan2(g.T[1, 1], g.T[0, 1])) - 30) % 90
        assert min(off, 90 - off) <= 10.0 + 1e-6
    can = _seen_from_above(objects.make_held_out("parmesan_can").mesh, 30, (0.5, 0.1, 0.0))
    angles = {
        round(np.rad2deg(np.arctan2(g.T[1, 1], g.T[0, 1])) % 180) for g in G.candidates(can, 0.0) if g.kind == "top"
    }
    assert len(angles) >= 12


def test_a_box_beside_a_taller_neighbour_is_taken_off_centre_away_from_it():
    """A 16 x 6 cm cookie box with a taller box standing 11 cm from its centre, along the line the
    fingers close on: the hand (21 cm along that line) meets the neighbour at every centred top
    grasp, and a top grasp shifted along the face away from the neighbour clears it."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    box = _seen_from_above(objects.make_held_out("cookie_box").mesh, 0, (0.5, 0.0, 0.0))  # long side along x
    tall = objects._box(0.08, 0.06, 0.26)
    neighbour = _seen_from_above(tall, 0, (0.55, 0.11, 0.0))  # beyond the box's +y face, toward its +x end
    clear = [g for g in G.candidates(box, 0.0) if G.count_collisions(g.T, g.width, neighbour) <= 3]
    centred = [g for g in G.candidates(box, 0.0) if g.kind == "top"]
    assert centred and all(G.count_collisions(g.T, g.width, neighbour) > 3 for g in centred)
    shifted = [g for g in clear if g.kind == "shifted"]
    assert shifted and all(g.T[0, 3] < 0.5 - 0.015 for g in shifted)  # off the centre, away from the neighbour


def test_side_grasps_stop_the_hand_short_of_the_objects_near_side():
    """A 12 x 4.5 cm macaroni box seen from above, long side toward the robot: a side grasp centred
    on it would put the hand's face 2 cm into its near end, so side grasps along its length are
    backed off along their approach until the face is SIDE_GAP short of it; a 22 cm box would need
    more than SIDE_BACK and gets no side grasp along its length."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    def side_along(cloud):
        return [g for g in G.candidates(cloud, 0.0) if g.kind == "side" and abs(g.T[0, 2]) > 0.95]

    box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 0, (0.5, 0.0, 0.0))
    if np.ptp(box[:, 0]) < np.ptp(box[:, 1]):  # the long side along x, toward the robot
        box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 90, (0.5, 0.0, 0.0))
    near = box[:, 0].min()
    along = side_along(box)
    assert along
    for g in along:
        face = g.T[:3, 3] + G.HAND_BOX[1][2] * g.T[:3, 2]  # the hand's face, on its axis
        assert abs((near - face[0]) - G.SIDE_GAP) < 0.004
        assert G.hand_on_object(g.T, box) <= 3
    long_box = _seen_from_above(objects._box(0.22, 0.05, 0.1), 0, (0.5, 0.0, 0.0))
    assert not side_along(long_box)


def test_the_hand_on_its_way_in_must_clear_the_object_itself(ik):
    """execute.hand_clear_along: the gripper's boxes at every configuration of a path. A move of the
    hand pointing down whose middle passes through a can's cloud is refused; the same move with the
    can 30 cm aside is clear."""
    from toolkit.robot.execute import hand_clear_along

    T0, T1 = np.eye(4), np.eye(4)
    T0[:3, :3] = T1[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down
    T0[:3, 3], T1[:3, 3] = (0.45, -0.2, 0.25), (0.45, 0.2, 0.25)
    qs = [ik.solve_any(T0, np.array(PANDA_HOME)).q]
    qs.append(ik.solve(T1, qs[0]).q)
    path = np.linspace(qs[0], qs[1], 20)
    mid = ik.fk(path[10])[:3, 3]
    g = np.random.default_rng(0)
    th = g.uniform(0, 2 * np.pi, 800)
    can = np.c_[0.03 * np.cos(th), 0.03 * np.sin(th), g.uniform(0.04, 0.12, 800)] + mid  # where the hand passes
    assert not hand_clear_along(ik, path, 0.06, cKDTree(can))
    assert hand_clear_along(ik, path, 0.06, cKDTree(can + (0.3, 0.0, 0.0)))


def test_carried_object_must_clear_the_scene(ik):
    """carried_clear: a 4 cm cube held at the TCP and carried 20 cm along x is blocked by points in
    its way, not by points 15 cm to its side."""
    from toolkit.robot import grasp as G
    from toolkit.robot.execute import carried_clear, straight_line

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    T1 = T0.copy()
    T1[0, 3] += 0.20
    line = straight_line(ik, q0, T0, T1)
    g = G.Grasp(T0, 0.04, "top", 1.0)
    cube = T0[:3, 3] + np.random.default_rng(0).uniform(-0.02, 0.02, (300, 3))
    wall = T0[:3, 3] + np.array([0.10, 0.0, 0.0]) + np.random.default_rng(1).uniform(-0.01, 0.01, (50, 3))
    assert not carried_clear(ik, line, g, cube, wall)
    assert carried_clear(ik, line, g, cube, wall + np.array([0.0, 0.15, 0.0]))


def test_the_carried_object_must_clear_the_unseen_backs_of_things(ik):
    """with_unseen_back fills in a cloud's far side (+x, away from the camera) by HIDDEN_FAR. A 4 cm
    cube held still beside a wall seen only up to 8 mm short of it in x passes the bare check, not
    the one with the wall's back filled in (a carried object can catch a neighbour's unseen back)."""
    from toolkit.robot import grasp as G
    from toolkit.robot.execute import CARRY_MARGIN, carried_clear
    from toolkit.robot.placements import HIDDEN_FAR, with_unseen_back

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    g = G.Grasp(T0, 0.04, "top", 1.0)
    cube = T0[:3, 3] + np.random.default_rng(0).uniform(-0.02, 0.02, (300, 3))
    wall = np.random.default_rng(1).uniform(-0.02, 0.02, (200, 3)) * [0.0, 1.0, 1.0]  # a face in the y-z plane
    wall += T0[:3, 3] + [-0.02 - CARRY_MARGIN - 0.008, 0.0, 0.0]  # its seen face 8 mm + margin short of the cube
    filled = with_unseen_back(wall)
    assert filled[:, 0].max() - wall[:, 0].max() == pytest.approx(HIDDEN_FAR, abs=1e-6)
    assert filled[:, 0].min() == pytest.approx(wall[:, 0].min(), abs=1e-6)
    assert carried_clear(ik, [q0], g, cube, wall)
    assert not carried_clear(ik, [q0], g, cube, filled)


def test_an_edge_cutting_into_the_carried_object_is_a_hit(ik):
    """carried_clear: the object's cloud is its surface. A 10 cm box seen as its faces (points 1 cm
    apart) is held still while an edge runs through its middle, 5 cm from every face point: the
    margin alone would pass it, the hull does not; the same edge 2 cm outside the box passes."""
    from toolkit.robot import grasp as G
    from toolkit.robot.execute import CARRY_MARGIN, carried_clear

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    g = G.Grasp(T0, 0.08, "top", 1.0)
    u = np.arange(-0.05, 0.0501, 0.01)
    a, b = (x.ravel() for x in np.meshgrid(u, u))
    h = np.full_like(a, 0.05)
    faces = np.concatenate(
        [np.c_[a, b, s * h] for s in (-1, 1)]
        + [np.c_[a, s * h, b] for s in (-1, 1)]
        + [np.c_[s * h, a, b] for s in (-1, 1)]
    )
    box = faces + T0[:3, 3]
    edge = T0[:3, 3] + np.c_[np.linspace(-0.02, 0.02, 9), np.zeros(9), np.zeros(9)]
    assert cKDTree(box).query(edge)[0].min() > CARRY_MARGIN
    assert not carried_clear(ik, [q0], g, box, edge)
    assert carried_clear(ik, [q0], g, box, edge + [0.0, 0.0, 0.07])


def test_goal_slack_allows_for_the_anchors_unseen_back():
    """Table 3's juice carton "behind" a cookie box (sparse-layout scene 270301): the camera does not see the box's
    back, so its cloud ends 1.1 cm short of it. A placement 4 mm behind the true back looks 1.5 cm clear
    on the clouds; goal_slack, taking the far side HIDDEN_FAR further, gives it less than the margin."""
    from toolkit.robot.placements import PLACE_MARGIN, goal_slack
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(270301, query_name="juice_carton", reachable=True, layout="sparse")
    pts, lab = sc.obs.points, sc.obs.labels
    anchor, query = pts[lab == sc.anchor], pts[lab == sc.query]
    back = sc.world.object_vertices(sc.anchor)[:, 0].max()
    assert back - anchor[:, 0].max() > 0.008  # the unseen part of the back
    placed = query + [back + 0.004 - query[:, 0].min(), 0.0, 0.0]  # truly 4 mm behind it
    assert placed[:, 0].min() - anchor[:, 0].max() > PLACE_MARGIN  # on the bare clouds: room to spare
    assert goal_slack(placed, anchor, ["behind"]) < PLACE_MARGIN
    assert goal_slack(placed + [0.03, 0.0, 0.0], anchor, ["behind"]) > PLACE_MARGIN


def test_goal_slack_allows_for_the_side_turned_from_the_camera():
    """goal_slack takes each box HIDDEN_SIDE further on its side facing away from the camera in y
    (the camera stands at y = 0): "right of" an anchor to the camera's right loses that much (its
    -y side is the unseen one, Table 3's mustard bottle 470600); a pair astride the camera's axis,
    whose facing sides are both seen, loses nothing."""
    from toolkit.robot.placements import HIDDEN_SIDE, goal_slack

    assert C.CAMERA_POS[1] == 0.0
    g = np.random.default_rng(4)
    cube = lambda y: g.uniform(-0.02, 0.02, (300, 3)) + [0.5, y, 0.05]
    for y_j, y_i in ((-0.30, -0.36), (0.04, -0.02)):  # 2 cm apart, both at y < 0; astride y = 0
        anchor, placed = cube(y_j), cube(y_i)
        raw = goal_slack(placed, anchor, ["right_of"], far=0.0, side=0.0)
        assert abs(raw - (anchor[:, 1].min() - placed[:, 1].max())) < 1e-9 and 0.015 < raw < 0.025
        want = raw - HIDDEN_SIDE if y_j < 0 else raw
        assert goal_slack(placed, anchor, ["right_of"]) == pytest.approx(want, abs=1e-9)


def test_placements_short_of_the_margin_go_largest_slack_first():
    """by_margin: of the placements whose goal lacks its margin, the one nearer to holding it (slack
    -0.5 cm, with the anchor's unseen back allowed for) is tried before the planner's first (-1 cm);
    one whose box, as seen, overlaps the anchor's in x (-3 cm) is left out."""
    from toolkit.robot.placements import HIDDEN_FAR, by_margin, goal_slack

    g = np.random.default_rng(3)
    cloud = g.uniform(-0.02, 0.02, (200, 3)) + [0.5, 0.3, 0.05]
    anchor = g.uniform(-0.03, 0.03, (300, 3)) + [0.5, 0.0, 0.05]
    o_j = anchor.mean(0)
    far = HIDDEN_FAR
    lower, worse, nearer = (np.array([dx, 0.0, 0.0, 0.0]) for dx in (0.04 + far, 0.02 + far, 0.045 + far))
    for d, want in ((lower, -0.01), (worse, -0.03), (nearer, -0.005)):
        x = cloud - cloud.mean(0) + o_j + d[:3]
        assert abs(goal_slack(x, anchor, ["behind"]) - want) < 0.003
        assert (goal_slack(x, anchor, ["behind"], far=0.0, side=0.0) < 0) == (d is worse)
    assert [tuple(d) for d in by_margin([lower, worse, nearer], cloud, anchor, o_j, ["behind"], anchor)] == [
        tuple(nearer),
        tuple(lower),
    ]


def test_a_placement_that_fails_the_goal_on_the_clouds_is_not_executed(ik):
    """The large pitcher "in front of" a neighbour (sparse-layout scene 170702), given a plan whose only
    placement stands level with the anchor in x: p_rho may pass it, but there the pitcher's box, as seen,
    overlaps the anchor's in x, so by_margin leaves it out and pick and place reports the trial
    unplanned, the pitcher where it stands."""
    from toolkit.models import load_models
    from toolkit.planning import Problem, find_placement, parts
    from toolkit.robot.placements import PLACE_TRIES, by_margin, goal_slack
    from toolkit.world.tasks import make_task as eval_scene
    from toolkit.world.transform import motion as placement_motion

    sc = eval_scene(170702, query_name="large_pitcher", reachable=True, layout="sparse")
    prob = Problem.of(sc, reach=C.REACH, check_support=True)
    res = find_placement(prob, parts.preset("full_lf100", *load_models()), seed=170702)
    assert res.found and prob.goal == ("in_front_of",)
    level = res.delta.copy()
    level[0] = 0.0  # the pitcher's centre level with the anchor's in x: "in front of" fails on the boxes
    res.rescored = level[None]
    for it in res.iterations:  # no other placement to fall back on
        it.feasible[:] = False
    lab = prob.labels
    cloud, anchor = prob.points[lab == prob.query], prob.points[lab == prob.anchor]
    others = prob.points[(lab != prob.query) & (lab > 0)]
    ranked = res.ranked(PLACE_TRIES)
    assert len(ranked) == 1
    M = placement_motion(ranked[0], cloud.mean(0), res.o_j)
    assert goal_slack(cloud @ M[:3, :3].T + M[:3, 3], anchor, prob.goal, far=0.0, side=0.0) < 0
    assert by_margin(ranked, cloud, others, res.o_j, prob.goal, anchor) == []
    b = sc.world.body_ids[prob.query - 1]
    before = sc.world.data.xipos[b].copy()
    ex = pick_and_place(sc.world, prob, res, ik)
    assert not ex.planned and not ex.grasped, ex.reason
    assert np.linalg.norm(sc.world.data.xipos[b] - before) < 1e-6  # nothing was executed


def test_the_can_behind_a_tall_pitcher_is_placed_with_the_hand_leaning_or_turned(ik, monkeypatch):
    """Table 3's parmesan can "behind" a pitcher (sparse-layout scene 370500). With tilted top
    approaches the hand leans 20 degrees away from the pitcher, so the planner's best placement is
    reached as planned, unturned. With the hand kept upright (no tilted approaches) every grasp of
    the can is from the side: a placement is reached unturned with the hand coming in from far round
    the can, and with the side approaches kept within 45 degrees of the robot's direction it is
    reached turned 45 degrees, the goal still holding with its margin on the clouds. Each time the
    can is placed (judged in MuJoCo after settling)."""
    from toolkit.models import load_models
    from toolkit.planning import Problem, find_placement, parts
    from toolkit.robot import grasp as G
    from toolkit.world.tasks import make_task as eval_scene

    scene = lambda: eval_scene(370500, query_name="parmesan_can", reachable=True, layout="sparse")  # noqa: E731
    sc = scene()
    prob = Problem.of(sc, reach=C.REACH, check_support=True)
    res = find_placement(prob, parts.preset("full_lf100", *load_models()), seed=1)
    ex = pick_and_place(sc.world, prob, res, ik)
    assert ex.grasp.kind == "tilted" and ex.rank == 0 and ex.turn == 0.0
    assert 15 < np.degrees(np.arccos(-ex.grasp.T[2, 2])) < 25  # the approach 20 degrees off vertical
    assert ex.grasped and ex.goal_holds and ex.placed
    monkeypatch.setattr(G, "TILTS", ())
    ex = pick_and_place(scene().world, prob, res, ik)  # the same scene afresh, the same plan
    assert ex.grasp.kind == "side" and ex.turn == 0.0
    assert ex.grasped and ex.goal_holds and ex.placed
    monkeypatch.setattr(G, "SIDE_ANGLES", (-45, -20, 0, 20, 45))
    ex = pick_and_place(scene().world, prob, res, ik)
    assert ex.grasp.kind == "side" and abs(ex.turn) > 0.5
    assert ex.grasped and ex.goal_holds and ex.placed


def test_a_mug_among_neighbours_is_reached_by_way_of_above_its_pregrasp(ik):
    """Table 3's red mug 270201 (dense): for some of its grasps the joint-space move from home to the
    pregrasp meets a neighbour. execute.entry_path then goes by way of a point above the pregrasp:
    every configuration on that way is clear of the scene, it starts ENTRY_ABOVE over the highest
    point in view and ends at the pregrasp; and the mug is placed."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import execute_plan
    from toolkit.robot import grasp as G
    from toolkit.robot.arm_check import CHECK_LINKS, ArmChecker
    from toolkit.robot.execute import ENTRY_ABOVE, GRASPS_PLANNED, HOME_SAMPLES, ArmView, entry_path
    from toolkit.robot.pipeline import plan_for_arm
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(270201, query_name="red_mug", reachable=True, layout="dense")
    full = preset("full_lf100", *load_models())
    problem, plan = plan_for_arm(sc, full, seed=270201)
    view, home = ArmView.of(problem, plan), np.array(PANDA_HOME)
    arm_hand = ArmChecker(sc.world, CHECK_LINKS + ("panda_link7",))
    best = G.plan_grasps(view.cloud, view.scene, ik, home, support_z=view.stand, max_keep=GRASPS_PLANNED[0])
    blocked = [(g, q) for g, q, _ in best if not arm_hand.clear(np.linspace(home, q, HOME_SAMPLES), view.raised)]
    assert blocked
    routes = [(g, entry_path(ik, view, g, q, home, arm_hand)) for g, q in blocked]
    routes = [(g, r) for g, r in routes if r is not None]
    assert routes
    for g, route in routes:
        assert len(route) > 1 and arm_hand.clear(route, view.raised)
        assert ik.fk(route[0])[2, 3] >= np.percentile(view.scene[:, 2], 99.9) + ENTRY_ABOVE - 0.005
        assert np.linalg.norm(ik.fk(route[-1])[:3, 3] - g.pregrasp()[:3, 3]) < 0.005
    o = execute_plan(sc, problem, plan, ik)
    assert o.planned and o.grasped and o.placed, o.reason


def test_the_juice_carton_beside_the_large_box_is_placed_clear_of_its_wall(ik):
    """Table 3's juice carton "behind" a mustard bottle, with the large box (sparse-layout scene 170352): the planner's
    fifth placement stands 6 mm from the box's side, where the carton would shift in the hand onto the
    box's top edge and fall. Kept clear of the kitchen's walls, it is placed, and stays."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import run
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(170352, big_box=True, query_name="juice_carton", reachable=True, layout="sparse")
    from toolkit.robot.placements import PLACE_MARGIN

    o = run(sc, preset("full_lf100", *load_models()), ik, seed=170352)
    ex = o.execution
    assert o.placed, o.reason
    assert ex.clearance >= PLACE_MARGIN and ex.moved < C.STABLE_DIST


def test_a_plan_the_arm_cannot_execute_is_made_again(ik):
    """Table 3's mustard bottle 270600 (dense): each plan finds placements, but the arm reaches none
    of them with any grasp; the pipeline plans again with draws of its own, as often as `replans`
    allows (once here; REPLANS in the evaluations), and then reports the trial unplanned with the
    cause."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import run
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(270600, query_name="mustard_bottle", reachable=True, layout="dense")
    seen = []  # (plan, k) for each plan, as the arm is about to try it
    full = preset("full_lf100", *load_models())
    o = run(sc, full, ik, seed=270600, replans=1, on_plan=lambda _, p, k: seen.append((p, k)))
    assert o.plans == 2 and [k for _, k in seen] == [0, 1]
    assert all(p.found for p, _ in seen)  # the planner found each: the arm had nothing to execute
    assert len({tuple(np.round(p.delta, 4)) for p, _ in seen}) == 2  # plans of their own draws
    assert not o.planned and "placement pose unreachable" in o.reason


def test_a_two_step_arrangement_is_carried_out_and_every_goal_holds(ik):
    """Two steps executed by the Panda in MuJoCo, the scene sensed again between them; at the end the
    ground truth holds for both steps' goals."""
    from toolkit.models import load_models
    from toolkit.planning import parts
    from toolkit.robot.arrangement import run_sequence, terms_hold
    from toolkit.world.goal_tasks import make_sequence_task

    rel, disc = load_models()
    task = make_sequence_task(SEQUENCE_TASK, 2)
    q1 = task.steps[0][0]
    before = task.world.object_pose(q1)[0]
    out = run_sequence(task.world, task.steps, parts.preset("full_lf100", rel, disc), ik, 0, task.obs)
    assert [s.placed for s in out.steps] == [True, True], [s.reason for s in out.steps]
    assert out.success and out.holds_at_end == [True, True]
    assert np.linalg.norm(task.world.object_pose(q1)[0] - before) > 0.05  # the first object really moved
    assert all(terms_hold(task.world, q, t) for q, t in task.steps)
    assert not np.array_equal(out.steps[0].problem.points, out.steps[1].problem.points)  # sensed again


def test_a_mug_whose_handle_pulls_its_top_face_off_the_axis_is_grasped_on_its_rim():
    """Sequence task (9, 2)'s red mug: its handle moves the top face's middle off the mug's axis, so
    the axis is found from the circle through the rim's points; the rim grasps lie on the rim."""
    from toolkit.robot.grasp import candidates
    from toolkit.world.goal_tasks import make_sequence_task

    task = make_sequence_task(9, 2)
    k = next(k for k in range(1, task.world.n_objects + 1) if task.world.spec.objects[k - 1].name == "red_mug")
    axis = task.world.object_pose(k)[0][:2]
    v = task.world.object_vertices(k)
    radius = np.median(np.linalg.norm(v[v[:, 2] > v[:, 2].max() - 0.005, :2] - axis, axis=1))
    rim = [g for g in candidates(task.obs.object_cloud(k)) if g.kind in ("rim", "tilted_rim")]
    off = [np.linalg.norm(g.T[:2, 3] - axis) - radius for g in rim]
    assert len(off) >= 3 and all(abs(d) < 0.005 for d in off), off
