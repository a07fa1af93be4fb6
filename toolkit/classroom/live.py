"""The arm as it moves: the newest frame of a running execution as the page's 3D view takes it.

    view = live_pose(world, qpos)   # {meshcat path: 4x4 matrix, column-major} of the robot and objects
    frames = LiveFrames(world, channel)   # run_sequence's on_frame: sends a frame every 1/SEND_FPS s

The execution job sends the newest frame the simulation made (robot.controller.FrameLog) at most
SEND_FPS times a wall-clock second, and at once when the phase changes, with every phase so far;
the page asks the session for it as often and sets each robot
and object geom's transform in its view (the paths viewer.Viewer.world gave them), so the arm
moves before the run ends.  A stop asked for ends the motion at the next frame (Cancelled).
"""

import time

import mujoco
import numpy as np

DIGITS = 4  # our choice: transforms rounded to 0.1 mm (the view needs no more)
SEND_FPS = 25  # our choice: frames sent a second while the arm moves (the page draws 10 or more)


class Cancelled(Exception):
    """The running job was asked to stop; the message says where it stopped."""


class LiveFrames:
    """run_sequence's on_frame(k, qpos, phase): every frame kept (the replay of a stopped motion), the
    newest sent on `channel` as ("live", {...}) every 1/SEND_FPS s and on each new phase (with the
    phases so far, so a page that polls slower than a short phase still names it), and Cancelled
    raised once the channel says stop."""

    def __init__(self, world, channel):
        self.world, self.channel, self.scratch = world, channel, mujoco.MjData(world.model)
        self.frames, self.step, self.phase, self.sent, self.phases = [], 0, "", 0.0, []

    def __call__(self, k: int, qpos, phase: str) -> None:
        self.frames.append(np.array(qpos))
        self.step, self.phase = k + 1, phase
        if self.channel.stopped():
            raise Cancelled(f"stopped at step {self.step}, during {phase or 'the motion'}")
        new_phase = not self.phases or self.phases[-1] != phase
        if new_phase:
            self.phases.append(phase)
        now = time.monotonic()
        if new_phase or now - self.sent >= 1.0 / SEND_FPS:
            self.sent = now
            pose = live_pose(self.world, qpos, self.scratch)
            frame = {"step": self.step, "phase": phase, "phases": list(self.phases), "pose": pose}
            self.channel.send(("live", frame))


DRAWN = (int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_MESH))  # the kinds viewer.Viewer.world draws


def moving_geoms(world) -> list:
    """(geom id, meshcat path) of every robot and object geom the viewer draws."""
    m, out = world.model, []
    for gi in range(m.ngeom):
        lab = world.geom_label[gi]
        if lab == 0 or int(m.geom_type[gi]) not in DRAWN:
            continue
        out.append((gi, f"/meshcat/world/{'robot' if lab < 0 else 'objects'}/g{gi}"))
    return out


def live_pose(world, qpos, scratch=None) -> dict:
    """The poses of the moving geoms at `qpos`, computed on `scratch` (an MjData of the world's model;
    the running simulation's own data is never touched)."""
    data = scratch if scratch is not None else mujoco.MjData(world.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(world.model, data)
    out = {}
    for gi, path in moving_geoms(world):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = data.geom_xmat[gi].reshape(3, 3), data.geom_xpos[gi]
        out[path] = np.round(T.T.reshape(-1), DIGITS).tolist()  # column-major, as meshcat reads it
    return out
