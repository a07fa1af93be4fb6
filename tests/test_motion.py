"""The motion's lines and paths (robot/motion.py) and the controller that runs it (robot/controller.py)."""

import numpy as np
import pytest

from toolkit.robot import ik as IKm
from toolkit.robot import trajectory
from toolkit.robot.settings import MOTION
from toolkit.world.panda import PANDA_HOME


@pytest.fixture(scope="module")
def ik():
    return IKm.IK()


def test_straight_line_keeps_the_tcp_on_the_segment(ik):
    from toolkit.robot.motion import straight_line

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


def test_home_path_rises_to_above_home_with_the_hand_turned_as_it_was(ik):
    """home_path: a straight line to above home that keeps the hand's orientation, then joint samples
    ending at home."""
    from toolkit.robot.motion import home_path

    home = np.array(PANDA_HOME)
    T = ik.fk(home)
    T[:3, 3] += (0.2, -0.15, -0.15)  # a lower pose out to the side, same orientation
    q = ik.solve(T, home).q
    line, arc = home_path(ik, q, home)
    assert line and np.allclose(arc[-1], home) and len(arc) == MOTION.home_samples
    end = ik.fk(line[-1])
    assert np.linalg.norm(end[:3, 3] - ik.fk(home)[:3, 3]) < 0.005
    assert np.allclose(end[:3, :3], ik.fk(q)[:3, :3], atol=0.05)


def test_segments_are_straight_in_joint_space_and_the_arm_tracks_them():
    """A ruckig segment is phase-synchronised: every sample lies on the straight line in joint space
    between its ends (the line the collision checks sample). Executed in MuJoCo (controller.track, with
    the velocity feed-forward) the arm stays within 5 mrad of it on every joint throughout."""
    from helpers import two_box_world

    from toolkit.robot.controller import FRAME_EVERY, track
    from toolkit.world import scene as S

    a, b = np.array(PANDA_HOME), np.array([1.07, 1.17, -0.29, -1.08, -1.07, 1.94, -0.22])  # a far side pregrasp
    tr = trajectory.chain([a, b])
    s = (tr.q - a) @ (b - a) / ((b - a) @ (b - a))
    assert np.abs(tr.q - (a + s[:, None] * (b - a))).max() < 1e-6 and np.all(np.diff(s) >= -1e-9)
    w = two_box_world((0.3, -0.4, 0.0), (0.35, -0.55, 0.0))  # out of the arm's way
    S.set_robot(w, a)
    frames = []
    track(w, tr, 0.04, frames)
    executed = np.array(frames)[:, w.arm_qpos]
    assert len(executed) == len(tr.q[::FRAME_EVERY])
    assert np.abs(executed - tr.q[::FRAME_EVERY]).max() < 5e-3


def test_a_mug_among_neighbours_is_reached_by_way_of_above_its_pregrasp(ik):
    """Table 3's red mug 270201 (dense): for some of its grasps the joint-space move from home to the
    pregrasp meets a neighbour. motion.entry_path then goes by way of a point above the pregrasp:
    every configuration on that way is clear of the scene, it starts entry_above over the highest
    point in view and ends at the pregrasp; and the mug is placed."""
    from toolkit.models import load_models
    from toolkit.planning import preset
    from toolkit.robot import execute_plan
    from toolkit.robot import grasp as G
    from toolkit.robot.clearance import WITH_WRIST, ArmChecker
    from toolkit.robot.motion import ArmView, entry_path
    from toolkit.robot.pipeline import plan_for_arm
    from toolkit.world.tasks import make_task as eval_scene

    sc = eval_scene(270201, query_name="red_mug", reachable=True, layout="dense")
    full = preset("full_lf100", *load_models())
    problem, plan = plan_for_arm(sc, full, seed=270201)
    view, home = ArmView.of(problem, plan), np.array(PANDA_HOME)
    arm_hand = ArmChecker(sc.world, WITH_WRIST)
    best = G.plan_grasps(view.cloud, view.scene, ik, home, support_z=view.stand, max_keep=MOTION.grasps_planned[0])
    blocked = [(g, q) for g, q, _ in best if not arm_hand.clear(np.linspace(home, q, MOTION.home_samples), view.raised)]
    assert blocked
    routes = [(g, entry_path(ik, view, g, q, home, arm_hand)) for g, q in blocked]
    routes = [(g, r) for g, r in routes if r is not None]
    assert routes
    for g, route in routes:
        assert len(route) > 1 and arm_hand.clear(route, view.raised)
        assert ik.fk(route[0])[2, 3] >= np.percentile(view.scene[:, 2], 99.9) + MOTION.entry_above - 0.005
        assert np.linalg.norm(ik.fk(route[-1])[:3, 3] - g.pregrasp()[:3, 3]) < 0.005
    o = execute_plan(sc, problem, plan, ik)
    assert o.planned and o.grasped and o.placed, o.reason


def test_the_grip_grows_with_the_object_from_a_light_touch_to_the_fingers_cap():
    from toolkit.robot.controller import grip_force
    from toolkit.world import panda

    rng = np.random.default_rng(0)
    cup = rng.uniform(-0.025, 0.025, (300, 3))  # 5 cm across: 0.125 litres
    bottle = rng.uniform([-0.05, -0.04, 0.0], [0.05, 0.04, 0.3], (300, 3))  # 2.4 litres
    flat = np.c_[rng.uniform(-0.03, 0.03, (50, 2)), np.zeros(50)]  # no volume: a degenerate hull
    assert grip_force(cup) == MOTION.grip_min
    assert grip_force(bottle) == panda.GRIP_FORCE
    assert grip_force(flat) == MOTION.grip_min
    corners = np.array([[x, y, z] for x in (-0.04, 0.04) for y in (-0.04, 0.04) for z in (0.0, 0.12)])
    mid = np.r_[corners, rng.uniform(corners.min(0), corners.max(0), (200, 3))]  # 0.768 litres
    assert MOTION.grip_min < grip_force(mid) < panda.GRIP_FORCE
    assert grip_force(mid) == pytest.approx(MOTION.grip_per_litre * 0.768, rel=0.03)


def test_the_release_opens_wider_than_an_object_that_held_the_fingers_apart():
    from toolkit.robot.controller import release_opening
    from toolkit.robot.hand import OPEN

    assert release_opening(0.027, np.array([0.02, 0.02])) == 0.027  # closed on it: the grasp's opening
    held = np.array([0.0278, 0.0279])  # a plum wider than its cloud showed kept the fingers at 5.6 cm
    assert release_opening(0.027, held) == pytest.approx(0.0279 + MOTION.width_margin)
    assert release_opening(0.035, np.array([0.038, 0.038])) == OPEN
