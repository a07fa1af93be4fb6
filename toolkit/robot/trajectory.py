"""Jerk-limited joint trajectories with ruckig, chained state to state between waypoints.

(The community build's intermediate waypoints call a remote service, so each pair of
consecutive waypoints is its own time-optimal segment at rest to rest, straight in joint space.)
"""

from dataclasses import dataclass

import numpy as np

from .. import config as C
from ..world import panda

TRAJ_SCALE = (0.35, 0.2, 0.02)  # our choice: fraction of the velocity, acceleration and jerk limits

# Franka Panda limits (datasheet), scaled down for a calm, well-tracked classroom motion (our choice)
VEL_LIMIT = panda.velocity_limits()
ACC_LIMIT = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
JERK_LIMIT = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])


@dataclass
class Trajectory:
    t: np.ndarray  # (T,) sample times (s)
    q: np.ndarray  # (T, 7) positions
    qd: np.ndarray  # (T, 7) velocities
    qdd: np.ndarray  # (T, 7) accelerations
    limits: tuple  # (vel, acc, jerk) the segments were computed with

    @property
    def duration(self):
        return float(self.t[-1]) if len(self.t) else 0.0


def limits(scale=TRAJ_SCALE):
    return VEL_LIMIT * scale[0], ACC_LIMIT * scale[1], JERK_LIMIT * scale[2]


def segment(q0, q1, dt=C.TIMESTEP, scale=TRAJ_SCALE):
    """One segment from rest at q0 to rest at q1, sampled every dt, along the straight line in joint
    space that the collision checks sample: ruckig's time-optimal profile of the path parameter
    s (0 to 1), its limits the tightest of the joints' (joint i moves s * (q1 - q0)_i)."""
    import ruckig

    q0, d = np.asarray(q0, float), np.asarray(q1, float) - np.asarray(q0, float)
    v, a, j = limits(scale)
    moving = np.abs(d) > 1e-12
    if not moving.any():
        z = np.zeros((1, 7))
        return np.zeros(1), q0[None], z, z.copy()
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [1.0]
    inp.current_velocity = inp.current_acceleration = [0.0]
    inp.target_velocity = inp.target_acceleration = [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (
        [float(np.min(x[moving] / np.abs(d[moving])))] for x in (v, a, j)
    )
    traj = ruckig.Trajectory(1)
    res = ruckig.Ruckig(1).calculate(inp, traj)
    if res not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise RuntimeError(f"ruckig could not plan the segment: {res}")
    ts = np.arange(0.0, traj.duration + dt, dt)
    ts[-1] = min(ts[-1], traj.duration)
    s, sd, sdd = (np.array(x)[:, 0] for x in zip(*(traj.at_time(float(t)) for t in ts)))
    return ts, q0 + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d


def chain(waypoints, dt=C.TIMESTEP, scale=TRAJ_SCALE):
    """Segments between consecutive waypoints, joined end to start."""
    t, q, qd, qdd, offset = [], [], [], [], 0.0
    for q0, q1 in zip(waypoints[:-1], waypoints[1:]):
        ts, a, b, c = segment(q0, q1, dt, scale)
        t.append(ts + offset), q.append(a), qd.append(b), qdd.append(c)
        offset += ts[-1] + dt
    if not t:
        w = np.asarray(waypoints, float).reshape(-1, 7)[:1]
        return Trajectory(np.zeros(1), w, np.zeros_like(w), np.zeros_like(w), limits(scale))
    return Trajectory(np.concatenate(t), np.concatenate(q), np.concatenate(qd), np.concatenate(qdd), limits(scale))
