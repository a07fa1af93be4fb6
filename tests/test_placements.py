"""The order pick and place tries the planner's placements in (robot/placements.py)."""

import numpy as np
import pytest

from toolkit import config as C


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
