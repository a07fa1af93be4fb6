"""Pick and place in MuJoCo (robot/pick_place.py), the pipeline's replanning and steps in sequence."""

import dataclasses

import numpy as np
import pytest

from toolkit import config as C
from toolkit.planning.problem import PlanResult, Problem
from toolkit.robot import ik as IKm
from toolkit.robot.pick_place import pick_and_place
from toolkit.robot.settings import MOTION


@pytest.fixture(scope="module")
def ik():
    return IKm.IK()


def _box_problem():
    from helpers import two_box_world

    from toolkit.world import sensing

    w = two_box_world((0.5, 0.1, 0.0), (0.55, -0.15, 0.0), s1=(0.05, 0.05, 0.1))
    with sensing.Sensor(w) as s:
        obs = s.observe()
    return w, Problem(obs.points, obs.labels, 1, [(("left_of",), 2)], obs.camera)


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


def test_the_can_behind_a_tall_pitcher_is_placed_with_the_hand_leaning_or_turned(ik):
    """Table 3's parmesan can "behind" a pitcher (sparse-layout scene 370500). With tilted top
    approaches the hand leans 20 degrees away from the pitcher, so the planner's best placement is
    reached as planned, unturned. With the hand kept upright (no tilted approaches) every grasp of
    the can is from the side: a placement is reached unturned with the hand coming in from far round
    the can, and with the side approaches kept within 45 degrees of the robot's direction it is
    reached turned 45 degrees, the goal still holding with its margin on the clouds. Each time the
    can is placed (judged in MuJoCo after settling)."""
    from toolkit.models import load_models
    from toolkit.planning import Problem, find_placement, parts
    from toolkit.world.tasks import make_task as eval_scene

    scene = lambda: eval_scene(370500, query_name="parmesan_can", reachable=True, layout="sparse")  # noqa: E731
    sc = scene()
    prob = Problem.of(sc, reach=C.REACH, check_support=True)
    res = find_placement(prob, parts.preset("full_lf100", *load_models()), seed=1)
    ex = pick_and_place(sc.world, prob, res, ik)
    assert ex.grasp.kind == "tilted" and ex.rank == 0 and ex.turn == 0.0
    assert 15 < np.degrees(np.arccos(-ex.grasp.X_WG[2, 2])) < 25  # the approach 20 degrees off vertical
    assert ex.grasped and ex.goal_holds and ex.placed
    upright = dataclasses.replace(MOTION, tilts=())
    ex = pick_and_place(scene().world, prob, res, ik, s=upright)  # the same scene afresh, the same plan
    assert ex.grasp.kind == "side" and ex.turn == 0.0
    assert ex.grasped and ex.goal_holds and ex.placed
    ex = pick_and_place(scene().world, prob, res, ik, s=dataclasses.replace(upright, side_angles=(-45, -20, 0, 20, 45)))
    assert ex.grasp.kind == "side" and abs(ex.turn) > 0.5
    assert ex.grasped and ex.goal_holds and ex.placed


def test_the_juice_carton_beside_the_large_box_is_placed_clear_of_its_wall(ik):
    """Table 3's juice carton "behind" a mustard bottle, with the large box (sparse-layout scene 170352): the planner's
    fifth placement stands 6 mm from the box's side, where the carton would shift in the hand onto the
    box's top edge and fall. Kept clear of the kitchen's walls, it is placed, and stays."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import run_task
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(170352, big_box=True, query_name="juice_carton", reachable=True, layout="sparse")
    from toolkit.robot.placements import PLACE_MARGIN

    o = run_task(sc, preset("full_lf100", *load_models()), ik, seed=170352)
    ex = o.execution
    assert o.placed, o.reason
    assert ex.clearance >= PLACE_MARGIN and ex.moved < C.STABLE_DIST


def test_a_plan_the_arm_cannot_execute_is_made_again(ik):
    """Table 3's mustard bottle 270600 (dense): each plan finds placements, but the arm reaches none
    of them with any grasp; the pipeline plans again with draws of its own, as often as `replans`
    allows (once here; REPLANS in the evaluations), and then reports the trial unplanned with the
    cause. The arm tries its two best grasps here (MotionSettings; eight in the evaluations): the same
    refusal, a quarter of the search."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import run_task
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(270600, query_name="mustard_bottle", reachable=True, layout="dense")
    seen = []  # (plan, k) for each plan, as the arm is about to try it
    full = preset("full_lf100", *load_models())
    two = dataclasses.replace(MOTION, grasps_tried=2, grasps_planned=(2, 8))
    o = run_task(sc, full, ik, seed=270600, replans=1, on_plan=lambda _, p, k: seen.append((p, k)), motion=two)
    assert o.plans == 2 and [k for _, k in seen] == [0, 1]
    assert all(p.found for p, _ in seen)  # the planner found each: the arm had nothing to execute
    assert len({tuple(np.round(p.delta, 4)) for p, _ in seen}) == 2  # plans of their own draws
    assert not o.planned and "placement pose unreachable" in o.reason


SEQUENCE_TASK = 0  # a two-step task (world.goal_tasks) the shipped models carry out


def test_a_two_step_arrangement_is_carried_out_and_every_goal_holds(ik):
    """Two steps executed by the Panda in MuJoCo, the scene sensed again between them; at the end the
    ground truth holds for both steps' goals."""
    from toolkit.models import load_models
    from toolkit.planning import parts
    from toolkit.robot.arrangement import run_sequence
    from toolkit.world.goal_tasks import make_sequence_task
    from toolkit.world.predicates import goal_holds

    rel, disc = load_models()
    task = make_sequence_task(SEQUENCE_TASK, 2)
    q1 = task.steps[0][0]
    before = task.world.object_pose(q1)[0]
    out = run_sequence(task.world, task.steps, parts.preset("full_lf100", rel, disc), ik, 0, task.obs)
    assert [s.placed for s in out.steps] == [True, True], [s.reason for s in out.steps]
    assert out.success and out.holds_at_end == [True, True]
    assert np.linalg.norm(task.world.object_pose(q1)[0] - before) > 0.05  # the first object really moved
    assert all(goal_holds(task.world, q, t) for q, t in task.steps)
    assert not np.array_equal(out.steps[0].problem.points, out.steps[1].problem.points)  # sensed again


def test_a_plum_wider_than_its_one_sided_cloud_showed_is_let_go_at_its_placement(ik):
    from toolkit.eval.table3 import queries
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot.pipeline import run_task
    from toolkit.world.seeds import table3_trial
    from toolkit.world.tasks import make_task

    seed = table3_trial(1, queries("ycb").index("018_plum"), 1, False)  # a Table 3 trial the plum failed
    task = make_task(seed, query_name="018_plum", reachable=True, object_set="ycb")
    rel, disc = load_models(None)
    seen_width = dataclasses.replace(MOTION, extra_opening=(0.0,))  # the fingers opened for the seen width
    o = run_task(task, preset("full_lf100", rel, disc), ik, seed=seed, replans=2, motion=seen_width)
    ex = o.execution
    assert ex.grasped and ex.grasp.width < 0.045, ex.reason  # its cloud showed 4 cm of its 5.5
    assert ex.placed, ex.reason
    assert ex.grip == MOTION.grip_min  # a light grip for a light fruit
