"""The controller: a chosen motion run by the Panda in MuJoCo.

The arm's position actuators track ruckig trajectories (trajectory.py) through the motion's
waypoints; the fingers, opened just wider than the object, close on it and hold it by friction
alone; the object is released 2 cm above its planned pose and left to settle.  Every FRAME_EVERY
physics steps a frame (qpos) is recorded for the viewer, into a FrameLog: it names the part of the
motion each frame belongs to (grasp, lift, carry, place, settle) and hands each to on_frame as it
is made, so a live view can follow the arm while the simulation runs.
"""

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .. import config as C
from ..world import panda
from .hand import OPEN, opening
from .motion import Motion
from .settings import MOTION, MotionSettings
from .trajectory import Trajectory, chain, limits

CLOSED = -C.GRIP_SQUEEZE  # the finger target when closing: past contact, so the grip force is its cap
TRACK_LEAD = np.array(panda.PANDA_KV) / np.array(panda.PANDA_KP)  # velocity feed-forward (s), see track
FRAME_EVERY = 25  # record a viewer frame every 25 physics steps (20 frames per simulated second)


class FrameLog(list):
    """The qpos frames of a motion; `phase` is the part of the motion running now, and
    on_frame(qpos, phase), if given, sees each frame as it is made."""

    def __init__(self, on_frame=None):
        super().__init__()
        self.on_frame, self.phase = on_frame, ""

    def append(self, q):
        super().append(q)
        if self.on_frame is not None:
            self.on_frame(q, self.phase)


def mark(frames, phase: str) -> None:
    """Name the part of the motion that starts now (a plain list of frames keeps no names)."""
    if isinstance(frames, FrameLog):
        frames.phase = phase


def track(world, traj: Trajectory, finger, frames: list, s: MotionSettings = MOTION, record=True) -> None:
    """Track a joint trajectory (positions and velocities); the finger command moves toward `finger`
    at s.finger_speed. MuJoCo's position actuator pushes kp (target - q) - kv q', which lags a moving
    target; a target led by TRACK_LEAD q'_des makes it kp (q_des - q) + kv (q'_des - q'), so the arm
    follows the very path that was checked against the scene.  Frames are appended to `frames`."""
    step = s.finger_speed * C.TIMESTEP
    for n, (q, qd) in enumerate(zip(traj.q, traj.qd)):
        world.data.ctrl[:7] = q + TRACK_LEAD * qd
        world.data.ctrl[7:9] += np.clip(finger - world.data.ctrl[7:9], -step, step)
        mujoco.mj_step(world.model, world.data)
        if record and n % FRAME_EVERY == 0:
            frames.append(world.data.qpos.copy())


def hold(world, finger, seconds, frames: list, s: MotionSettings = MOTION) -> None:
    """Keep the arm where it is commanded for `seconds` while the fingers move toward `finger`."""
    q = np.repeat(world.data.ctrl[None, :7], int(seconds / C.TIMESTEP), 0)
    traj = Trajectory(np.arange(len(q)) * C.TIMESTEP, q, np.zeros_like(q), np.zeros_like(q), limits())
    track(world, traj, finger, frames, s)


def grip_force(carried: np.ndarray, s: MotionSettings = MOTION) -> float:
    """The force (N) each finger squeezes with: s.grip_per_litre for each litre of the object's hull
    as seen (its cloud with its unseen back), within [s.grip_min, the actuator's cap].  A light cup
    squeezed as hard as a full bottle is thrown from the fingers."""
    try:
        litres = ConvexHull(carried).volume * 1000.0
    except (QhullError, ValueError):
        litres = 0.0
    return float(np.clip(s.grip_per_litre * litres, s.grip_min, panda.GRIP_FORCE))


def set_grip(world, force: float) -> None:
    """Cap each finger's force at `force` (N), as the Franka Hand's grasp command takes one: the
    fingers, aimed 2 cm past contact, then squeeze with the cap."""
    world.model.actuator_forcerange[7:9] = (-force, force)


def release_opening(wide: float, held, s: MotionSettings = MOTION) -> float:
    """Each finger's travel at the release: the grasp's opening, or s.width_margin wider than the
    fingers hold the object where it is wider than the cloud showed (a plum seen from one side)."""
    return min(max(wide, float(np.max(held)) + s.width_margin), OPEN)


def tcp_position(world) -> np.ndarray:
    return world.data.site_xpos[world.model.site("panda/tcp").id].copy()


def run_motion(world, ik, query: int, m: Motion, q_obs, q_home, frames: list, s: MotionSettings = MOTION, force=None):
    """Track the chosen motion in MuJoCo, recording frames: pick with `force` a finger (the
    actuator's cap when None), and where the object rose with the hand (at least s.lifted_fraction
    of the planned lift, moving as the hand did within s.lift_follow), place.  Returns (grasped,
    the object's centre of mass before the pick)."""
    wp, lines = m.waypoints, m.lines
    b = world.body_ids[query - 1]
    com0 = world.data.xipos[b].copy()
    # --- pick
    wide = opening(m.grasp.width, s)  # the fingers opened just wider than the object, as every check assumes
    set_grip(world, panda.GRIP_FORCE if force is None else force)
    mark(frames, "grasp")
    track(world, chain([q_obs, q_home] + m.entry + lines["approach"]), wide, frames, s)
    hold(world, CLOSED, s.close_time, frames, s)  # close the fingers
    tcp0 = tcp_position(world)
    mark(frames, "lift")
    track(world, chain([wp["grasp"]] + lines["lift"]), CLOSED, frames, s)
    tcp1, com1 = tcp_position(world), world.data.xipos[b].copy()
    lift = ik.fk(wp["lift"])[2, 3] - ik.fk(wp["grasp"])[2, 3]  # the planned lift, s.lift_min or more
    rose = com1[2] - com0[2] > s.lifted_fraction * lift
    grasped = bool(rose and np.linalg.norm((com1 - com0) - (tcp1 - tcp0)) < s.lift_follow)
    if not grasped:
        track(world, chain([wp["lift"], q_home]), wide, frames, s)
        return False, com0
    # --- place
    mark(frames, "carry")
    track(world, chain([wp["lift"]] + lines["carry"] + lines["standoff"] + lines["release"]), CLOSED, frames, s)
    mark(frames, "place")
    held = world.data.qpos[world.finger_qpos]
    world.data.ctrl[7:9] = held  # release the squeeze at once (a gripper's stop), then open, 2 cm above
    opened = release_opening(wide, held, s)
    hold(world, opened, s.release_hold, frames, s)  # the pose
    back = [wp["release"]] + lines["retreat"] + lines["depart"] + m.home_line + [q_home]
    track(world, chain(back), opened, frames, s)
    mark(frames, "settle")
    hold(world, OPEN, C.EVAL_SETTLE_STEPS * C.TIMESTEP, frames, s)  # let it settle
    return True, com0


def back_to_observe(world, q_obs, frames: list, s: MotionSettings = MOTION) -> None:
    """From home back to the observing pose, the way the motion came, so the camera sees the scene again."""
    mark(frames, "back to observe")
    track(world, chain([np.array(panda.PANDA_HOME), np.asarray(q_obs, float)]), OPEN, frames, s)
