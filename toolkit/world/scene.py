"""A MuJoCo world: kitchen + Panda + objects, composed with dm_control.mjcf.

SceneSpec (what to build) -> build_world (compile) -> settle (physics until
at rest).  sample_spec draws a random SceneSpec from a seed, in one of two
layouts (config.LAYOUTS); a scene that does not settle is resampled with the next
sub-seed.
"""

from dataclasses import dataclass, field

import mujoco
import numpy as np
from dm_control import mjcf

from .. import config as C
from . import kitchen, layouts, object_sets, objects, panda, seeds

PANDA_OBSERVE = (2.8, 0.3, 0.0, -1.6, 0.0, 1.8, 0.785)  # our choice: arm folded behind the base, out of the camera view
CAMERA_TARGET = (0.47, -0.1, -0.05)
CAMERA_FOVY = 54.0
P_DRAWER_OPEN = 0.5  # our choice: how often the top drawer is open
SETTLE_MAX_STEPS = 1500  # our choice: settle for up to 3 s
SETTLE_VEL = 0.005  # our choice: settled when all objects move slower than 5 mm/s


@dataclass
class SceneSpec:
    objects: list  # ObjectSpec per object (segment ids 1..K in this order)
    poses: np.ndarray  # (K, 4) initial x, y, z (base), yaw
    drawer_open: bool = False
    big_box: bool = False
    seed: int = 0
    robot_q: tuple = PANDA_OBSERVE


@dataclass
class World:
    spec: SceneSpec
    model: mujoco.MjModel
    data: mujoco.MjData
    body_ids: np.ndarray  # (K,) MuJoCo body id of object k+1
    geom_label: np.ndarray  # (ngeom,) segment id: 0 static, 1..K objects, -1 robot
    geom_part: np.ndarray  # (ngeom,) index into kitchen.STATIC_PARTS, -1 if not static
    arm_qpos: np.ndarray = field(default=None)  # qpos addresses of the 7 arm joints
    finger_qpos: np.ndarray = field(default=None)

    @property
    def n_objects(self):
        return len(self.spec.objects)

    def object_pose(self, k: int) -> tuple:
        """(pos (3,), rotation (3,3)) of object k (1-based) in the world frame."""
        b = self.body_ids[k - 1]
        return self.data.xpos[b].copy(), self.data.xmat[b].reshape(3, 3).copy()

    def object_vertices(self, k: int) -> np.ndarray:
        """World-frame vertices of object k's exact mesh."""
        p, R = self.object_pose(k)
        return self.spec.objects[k - 1].mesh.vertices @ R.T + p

    def object_hull(self, k: int) -> np.ndarray:
        """World-frame vertices of the convex hull of object k's exact mesh."""
        p, R = self.object_pose(k)
        return self.spec.objects[k - 1].mesh.convex_hull.vertices @ R.T + p

    def set_object_pose(self, k: int, pos, quat, forward: bool = True) -> None:
        """Put object k (1-based) at pos (3,) with orientation quat (w, x, y, z) in the world frame;
        forward: recompute the positions (mj_forward) so the poses read back at once."""
        a = self.object_qpos_adr(k)
        self.data.qpos[a : a + 3], self.data.qpos[a + 3 : a + 7] = pos, quat
        if forward:
            mujoco.mj_forward(self.model, self.data)

    def object_qpos_adr(self, k):
        j = self.model.body_jntadr[self.body_ids[k - 1]]
        return self.model.jnt_qposadr[j]

    def object_speeds(self):
        out = []
        for b in self.body_ids:
            dof = self.model.jnt_dofadr[self.model.body_jntadr[b]]
            out.append(np.linalg.norm(self.data.qvel[dof : dof + 3]))
        return np.array(out)


def _yaw_quat(yaw):
    return (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))


def build_mjcf(spec: SceneSpec) -> mjcf.RootElement:
    """The scene as an mjcf.RootElement (also used by the viewer)."""
    root = kitchen.build_kitchen(spec.drawer_open, spec.big_box)
    robot = mjcf.from_xml_string(panda.panda_mjcf_xml(), model_dir="/")
    robot.model = "panda"
    root.attach(robot)
    cam_xy = kitchen.look_at_xyaxes(C.CAMERA_POS, CAMERA_TARGET)
    root.worldbody.add("camera", name="rgbd", pos=C.CAMERA_POS, xyaxes=cam_xy, fovy=CAMERA_FOVY)
    for k, (obj, pose) in enumerate(zip(spec.objects, spec.poses), start=1):
        body = root.worldbody.add("body", name=f"obj{k}", pos=pose[:3], quat=_yaw_quat(pose[3]))
        body.add("freejoint", name=f"obj{k}_free")
        share = obj.mass / sum(p.volume for p in obj.parts)
        for n, part in enumerate(obj.parts):
            mesh = objects.add_mesh(root.asset, f"obj{k}_mesh{n}", part)
            body.add(
                "geom",
                name=f"obj{k}_geom{n}",
                type="mesh",
                mesh=mesh,
                rgba=obj.rgba,
                mass=share * part.volume,
                friction=(obj.friction, 0.005, obj.rolling or 0.0001),
                condim=6 if obj.rolling else 4,  # rolling friction counts only with condim 6
                solref=(0.01, 1),
                priority=1,
            )
    return root


def build_world(spec: SceneSpec) -> World:
    """Compile a SceneSpec into a World (robot at spec.robot_q, fingers open)."""
    root = build_mjcf(spec)
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), assets=root.get_assets())
    data = mujoco.MjData(model)
    body_ids = np.array([model.body(f"obj{k}").id for k in range(1, len(spec.objects) + 1)], int)
    geom_label = np.zeros(model.ngeom, int)  # 0 static, k for object k, -1 robot
    geom_part = -np.ones(model.ngeom, int)
    for g in range(model.ngeom):
        b = model.geom_bodyid[g]
        if b in body_ids:
            geom_label[g] = int(np.where(body_ids == b)[0][0]) + 1
        elif b != 0 or model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            geom_label[g] = -1  # Panda links (link0 is a mesh fixed in the world body)
        else:
            part = model.geom(g).name.rsplit("_", 1)[0]
            geom_part[g] = kitchen.STATIC_PARTS.index(part) if part in kitchen.STATIC_PARTS else 0
    arm = np.array([model.jnt_qposadr[model.joint(f"panda/{n}").id] for n in panda.ARM_JOINTS])
    fing = np.array([model.jnt_qposadr[model.joint(f"panda/{n}").id] for n in panda.FINGER_JOINTS])
    world = World(spec, model, data, body_ids, geom_label, geom_part, arm, fing)
    set_robot(world, spec.robot_q, 0.04)
    return world


def set_robot(world: World, q, finger: float = 0.04) -> None:
    """Put the arm at q (and hold it there): qpos and actuator targets."""
    world.data.qpos[world.arm_qpos] = q
    world.data.qpos[world.finger_qpos] = finger
    world.data.ctrl[:7] = q
    world.data.ctrl[7:9] = finger
    mujoco.mj_forward(world.model, world.data)


def step(world: World, n: int = 1) -> None:
    """n physics steps, then positions recomputed so xpos matches qpos."""
    mujoco.mj_step(world.model, world.data, n)
    mujoco.mj_forward(world.model, world.data)


def settle(world: World, max_steps: int = SETTLE_MAX_STEPS, min_steps: int = 200, calm_checks: int = 3) -> bool:
    """Run physics until every object stays slower than SETTLE_VEL for `calm_checks` checks
    50 steps apart (a momentary stop, e.g. balanced on an edge, does not count); True if it settled."""
    calm = 0
    for i in range(0, max_steps, 50):
        step(world, 50)
        calm = calm + 1 if world.object_speeds().max(initial=0) < SETTLE_VEL else 0
        if i + 50 >= min_steps and calm >= calm_checks:
            return True
    return False


# ------------------------------------------------------------------ random scenes
def sample_spec(
    rng,
    n_objects=None,
    families=objects.FAMILIES,
    held_out=(),
    drawer_open=None,
    big_box=None,
    seed=0,
    layout=C.LAYOUT,
    object_set=None,
):
    """Draw object models and their drop poses, by `layout` (layouts.py): "dense" (the paper's
    clutter) or "sparse" (objects dropped apart, fewer stacks).  The objects are drawn from
    `families` (the training families), or are `held_out` (names, in turn), or, with object_set,
    are drawn from that set's novel objects (object_sets.task_objects: e.g. the YCB scans)."""
    for f in families:
        if f not in objects.FAMILIES:
            raise ValueError(f"unknown object family {f!r}; choose from {', '.join(objects.FAMILIES)}")
    C.check_layout(layout)
    n = int(n_objects or rng.integers(C.MIN_OBJECTS, C.MAX_OBJECTS + 1))
    drawer_open = bool(rng.random() < P_DRAWER_OPEN) if drawer_open is None else drawer_open
    big_box = bool(rng.random() < 0.25) if big_box is None else big_box  # our choice: 1 in 4 scenes
    pool = list(held_out)
    if object_set is not None:
        pool = list(rng.choice(object_sets.task_objects(object_set), n, replace=False))

    def make(k):
        if pool:
            return object_sets.novel_object(pool[k % len(pool)])
        return objects.make_object(families[rng.integers(len(families))], rng)

    if layout == "sparse":
        objs, poses = layouts.sparse_layout(rng, n, make, drawer_open, big_box)
    else:
        objs = [make(k) for k in range(n)]
        objs, poses = layouts.dense_layout(rng, objs, drawer_open, big_box)
    return SceneSpec(objs, poses, drawer_open, big_box, seed)


def _valid(world):
    """Objects stayed on a surface near where they were dropped and none fell to the floor."""
    for k in range(1, world.n_objects + 1):
        p, R = world.object_pose(k)
        p0 = world.spec.poses[k - 1]
        if np.hypot(*(p[:2] - p0[:2])) > 0.06 or abs(p[2] - p0[2]) > 0.01:
            return False  # slid away, fell, or sank into its support: not the configuration we built
        if R[2, 2] < 0.95:  # tipped over: not the stable configuration we asked for
            return False
    return True


def _stays_put(world, steps=250, tol=0.002):
    """No object moves more than 2 mm in 250 further steps (then the state is kept)."""
    before = world.data.xpos[world.body_ids].copy()
    step(world, steps)
    return float(np.linalg.norm(world.data.xpos[world.body_ids] - before, axis=1).max(initial=0)) < tol


def random_world(seed: int, max_tries: int = 20, **kw) -> World:
    """A settled random World; same seed, same scene.  Unsettled draws are resampled."""
    for t in range(max_tries):
        rng = seeds.rng("layout", seed, t)
        spec = sample_spec(rng, seed=seed, **kw)
        if spec.poses.shape[0] < 2:
            continue
        world = build_world(spec)
        if settle(world) and _valid(world) and _stays_put(world):
            return world
    raise RuntimeError(f"scene seed {seed}: no stable scene in {max_tries} draws")


def stacks(world: World) -> list:
    """(upper, lower) pairs of objects where one rests on the other: its base within 1 cm of the
    other's top, their footprints overlapping."""
    boxes = [(v.min(0), v.max(0)) for v in (world.object_vertices(k) for k in range(1, world.n_objects + 1))]
    out = []
    for i, (lo_i, hi_i) in enumerate(boxes, start=1):
        for j, (lo_j, hi_j) in enumerate(boxes, start=1):
            overlap = (lo_i[:2] < hi_j[:2]).all() and (lo_j[:2] < hi_i[:2]).all()
            if i != j and overlap and abs(lo_i[2] - hi_j[2]) < 0.01:
                out.append((i, j))
    return out


def world_with_stack(seed: int, tries: int = 50, **kw) -> World:
    """The first random world from `seed` on (seed, seed + 1, ...) that holds a stack."""
    for s in range(seed, seed + tries):
        world = random_world(s, **kw)
        if stacks(world):
            return world
    raise RuntimeError(f"no scene with a stack among seeds {seed} .. {seed + tries - 1}")
