"""The arm as it moves: the newest frame of a running execution as the page's 3D view takes it.

    view = live_pose(world, qpos)   # {meshcat path: 4x4 matrix, column-major} of the robot and objects

The session keeps the newest frame the simulation made (robot.controller.FrameLog); the page asks
for it a few times a second while Execute runs and sets each robot and object geom's transform
in its view (the paths viewer.Viewer.world gave them), so the arm moves before the run ends.
"""

import mujoco
import numpy as np

DIGITS = 4  # our choice: transforms rounded to 0.1 mm (the view needs no more)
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
