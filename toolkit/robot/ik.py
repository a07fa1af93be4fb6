"""Whole-arm inverse kinematics with placo on the same URDF MuJoCo simulates.

A frame task drives panda_hand_tcp to the target pose; joint limits are hard constraints
of placo's QP; the base is fixed and the fingers are masked.  A target that cannot be
reached within 5 mm and 3 degrees is reported (None and the residual), not forced.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..world import panda

IK_LIMIT_MARGIN = 0.15  # our choice (rad): an IK solution this close to a joint limit is retried from a turned seed

POS_TOL, ROT_TOL = 0.005, np.deg2rad(3.0)  # our choice: a pose is reached within 5 mm and 3 degrees


@dataclass
class IKResult:
    q: np.ndarray | None
    pos_err: float
    rot_err: float

    @property
    def ok(self):
        return self.q is not None


class IK:
    def __init__(self):
        import placo

        self.robot = panda.placo_robot()
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(True)
        self.solver.enable_joint_limits(True)
        for f in panda.FINGER_JOINTS:
            self.solver.mask_dof(f)
        self.task = self.solver.add_frame_task("panda_hand_tcp", np.eye(4))
        self.task.configure("tcp", "soft", 1.0, 1.0)
        self.reg = self.solver.add_regularization_task(1e-4)
        self.lim = panda.joint_limits()

    def fk(self, q, frame: str = "panda_hand_tcp") -> np.ndarray:
        """X_WF at arm configuration q: the frame's pose in the world (the TCP's, X_WG, by default)."""
        self.set_q(q)
        return self.robot.get_T_world_frame(frame)

    def set_q(self, q):
        for n, v in zip(panda.ARM_JOINTS, q):
            self.robot.set_joint(n, float(v))
        self.robot.update_kinematics()

    def q(self):
        return np.array([self.robot.get_joint(n) for n in panda.ARM_JOINTS])

    def solve(self, X_WG: np.ndarray, q_seed, iters: int = 200) -> IKResult:
        """q with FK(q) = X_WG (the TCP's pose in the world), starting from q_seed; None if unreachable."""
        self.set_q(np.clip(q_seed, self.lim[:, 0] + 1e-3, self.lim[:, 1] - 1e-3))
        self.task.T_world_frame = X_WG
        for _ in range(iters):
            self.solver.solve(True)
            self.robot.update_kinematics()
            pe, re = self.error(X_WG)
            if pe < 1e-4 and re < 1e-3:
                break
        pe, re = self.error(X_WG)
        q = self.q()
        inside = np.all(q >= self.lim[:, 0] - 1e-6) and np.all(q <= self.lim[:, 1] + 1e-6)
        return IKResult(q if (pe < POS_TOL and re < ROT_TOL and inside) else None, pe, re)

    def solve_any(self, X_WG: np.ndarray, q_seed) -> IKResult:
        """solve() from q_seed and, where that fails or ends within IK_LIMIT_MARGIN of a joint limit (a
        far, low target from home often does, and no straight line can start from such a pose), also
        from q_seed with the base joint turned to face the target; the solution farther from its limits."""
        r = self.solve(X_WG, q_seed)
        if r.ok and self.margin(r.q) >= IK_LIMIT_MARGIN:
            return r
        turned = np.array(q_seed, float)
        turned[0] = np.clip(np.arctan2(X_WG[1, 3], X_WG[0, 3]), self.lim[0, 0], self.lim[0, 1])
        r2 = self.solve(X_WG, turned)
        if not r.ok or (r2.ok and self.margin(r2.q) > self.margin(r.q)):
            return r2
        return r

    def margin(self, q):
        """The smallest distance (rad) of q to a joint limit."""
        return float(np.min(np.minimum(q - self.lim[:, 0], self.lim[:, 1] - q)))

    def error(self, X_WG):
        """(position error in m, rotation error in rad) of the TCP now against X_WG: |p - p*| and the
        angle of R^T R* (arccos((trace - 1) / 2)), in plain float arithmetic (this runs every solver step)."""
        X = self.robot.get_T_world_frame("panda_hand_tcp")
        d = X[:3, 3] - X_WG[:3, 3]
        R = X[:3, :3].T @ X_WG[:3, :3]
        c = (R[0, 0] + R[1, 1] + R[2, 2] - 1) / 2
        return math.sqrt(d.dot(d)), float(np.arccos(min(1.0, max(-1.0, float(c)))))
