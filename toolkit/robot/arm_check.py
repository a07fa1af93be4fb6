"""The Panda's arm links against the scene's points: would an arm configuration run into the scene?

The gripper is checked with its boxes (grasp.py, execute.hand_clear). The forearm matters too: in a
low side grasp it comes in behind the hand and can hit a neighbour on the way down. Each link's
collision mesh (the STL MuJoCo loaded from the URDF) is taken as its convex hull, placed by forward
kinematics on a scratch copy of the simulator's state, and the scene points inside it, grown by
ARM_MARGIN, are counted. Only the robot's own geometry comes from the simulator; the scene is the
segmented cloud, as everywhere in planning.
"""

import mujoco
import numpy as np
from scipy.spatial import ConvexHull

CHECK_LINKS = ("panda_link2", "panda_link3", "panda_link4", "panda_link5", "panda_link6")  # the arm's links
# checked against the scene on the way down to a placement (the gripper has its boxes)
ARM_MARGIN = 0.01  # our choice: scene points within 1 cm of an arm link count as a hit
PLACE_CLEAR = 3  # our choice: the hand at the standoff and release poses may hold at most 3 scene points (noise)


class ArmChecker:
    def __init__(self, world, links=CHECK_LINKS):
        m = world.model
        self.model, self.data, self.arm_qpos = m, mujoco.MjData(m), world.arm_qpos
        self.hulls = []  # (geom id, (F, 3) face normals, (F,) offsets, bounding radius)
        names = {f"panda/{n}" for n in links}
        for g in range(m.ngeom):
            if m.body(m.geom_bodyid[g]).name not in names or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH:
                continue
            mesh = m.geom_dataid[g]
            start = m.mesh_vertadr[mesh]
            v = m.mesh_vert[start : start + m.mesh_vertnum[mesh]]  # in the geom's frame
            eq = ConvexHull(v).equations
            self.hulls.append((g, eq[:, :3], eq[:, 3], float(np.linalg.norm(v, axis=1).max())))

    def hits(self, q, points, margin=ARM_MARGIN):
        """How many of the points lie inside the links (grown by margin) at arm configuration q."""
        self.data.qpos[self.arm_qpos] = q
        mujoco.mj_kinematics(self.model, self.data)
        n = 0
        for g, normals, offsets, radius in self.hulls:
            p, R = self.data.geom_xpos[g], self.data.geom_xmat[g].reshape(3, 3)
            near = points[np.einsum("ij,ij->i", points - p, points - p) < (radius + margin) ** 2]
            if len(near):
                local = (near - p) @ R  # world -> geom frame
                n += int(np.all(local @ normals.T + offsets <= margin, axis=1).sum())
        return n

    def clear(self, qs, points, allowed=PLACE_CLEAR):
        """Every configuration of the path qs holds at most `allowed` points (sensor noise)."""
        return all(self.hits(q, points) <= allowed for q in qs)
