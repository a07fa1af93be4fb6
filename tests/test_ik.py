"""Inverse kinematics (robot/ik.py) and ruckig trajectories (robot/trajectory.py)."""

import numpy as np
import pytest

from toolkit.robot import ik as IKm
from toolkit.robot import trajectory
from toolkit.world import panda
from toolkit.world.panda import PANDA_HOME
from toolkit.world.scene import PANDA_OBSERVE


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
