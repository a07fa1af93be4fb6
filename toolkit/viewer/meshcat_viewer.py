"""The browser viewer: meshcat scenes drawn from the toolkit's own data, step by step.

Two forms of playback:
  live      a meshcat server we start on 127.0.0.1 (live.py); with step=True the viewer waits for
            Enter between steps;
  recorded  every step is a stretch of meshcat's animation timeline (STEP_SECONDS, or as long as
            the motion recorded in it, in simulated time); `recording()` hands them to page.py,
            which writes one self-contained page with the text, the legend and the steps beside
            the 3D view.
The same commands feed both, so the page shows what the live view showed.  Layers have stable
paths ("world/kitchen", "cloud/scene", "plan/iter0/samples", ...) to toggle in meshcat's controls.
A step can frame what it is about (a camera pose) and carry narration and pictures.
"""

import base64
import os
import sys

import msgpack
import numpy as np
import umsgpack
from meshcat import geometry as g
from meshcat import transformations as tf
from meshcat.animation import Animation
from meshcat.commands import Delete, SetAnimation, SetObject, SetProperty, SetTransform
from meshcat.path import Path
from meshcat.servers.tree import SceneTree, find_node

from .colours import PALETTE, css, segment_colors
from .live import LiveServer
from .recording import FPS, OVERVIEW, STEP_SECONDS, Recording, Step


def _caller_line():
    """The line of the running script (the __main__ file) that called into the viewer, if any."""
    main = os.path.abspath(getattr(sys.modules.get("__main__"), "__file__", "") or "")
    frame = sys._getframe(2)  # the caller of the viewer's method that asks
    while frame is not None:
        if os.path.abspath(frame.f_code.co_filename) == main:
            return frame.f_lineno
        frame = frame.f_back
    return None


class Viewer:
    def __init__(self, live=False, port=7000, step=False, title="toolkit"):
        self.tree, self.title = SceneTree(), title
        self.live, self.wait_steps = live, step and live
        self.server, self.url = None, None  # live.LiveServer in live mode, and the page's address
        self.steps = []  # Step records, in order
        self.intro = []  # narration before the first step
        self.layers = {}  # path -> step index (None: always visible)
        self.anim = Animation(default_framerate=FPS)
        self.legend = {}  # label -> (css colour, style): what the colours mean
        self.segment_rgb = {}  # segment id -> rgb of the object's mesh (clouds are drawn in the same colours)
        self.goal = None  # the task in words, for the page
        if live:
            self.server = LiveServer(port)
            self.url = self.server.url

    # ------------------------------------------------------------ the live server (live.py)
    @property
    def proc(self):
        return None if self.server is None else self.server.proc

    @property
    def socket(self):
        return None if self.server is None else self.server.socket

    def close(self) -> None:
        """Stop the live server, if we started one."""
        if self.server is not None:
            self.server.close()
            self.server = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ commands
    def _send(self, cmd):
        data = cmd.lower()
        packed = pack(data)
        path = [p for p in data["path"].split("/") if p]
        node = find_node(self.tree, path)
        if data["type"] == "set_object":
            node.object, node.properties = packed, []
        elif data["type"] == "set_transform":
            node.transform = packed
        elif data["type"] == "set_property":
            node.properties.append(packed)
        elif data["type"] == "set_animation":
            node.animation = packed
        elif data["type"] == "delete" and path:
            parent = find_node(self.tree, path[:-1])
            if path[-1] in parent:
                del parent[path[-1]]
        if self.server is not None:
            self.server.send(data["type"], data["path"], packed)

    def _path(self, name):
        return Path(("meshcat",) + tuple(p for p in name.split("/") if p))

    def set_object(self, name, geometry, material=None, pose=None, keep=False):
        """Draw `geometry` at layer `name`; it belongs to the current step unless keep (or no step yet)."""
        self._send(SetObject(geometry, material, self._path(name)))
        if pose is not None:
            self._send(SetTransform(pose, self._path(name)))
        self.layers[name] = None if (keep or not self.steps) else len(self.steps) - 1

    def set_transform(self, name, pose):
        self._send(SetTransform(pose, self._path(name)))

    def delete(self, name):
        self._send(Delete(self._path(name)))
        self.layers.pop(name, None)

    def look_at(self, eye=OVERVIEW[0], target=OVERVIEW[1]):
        """Place meshcat's camera (world frame, z up) and hide the grid."""
        for cmd in self.camera_commands(eye, target):
            self._send(cmd)
        self._send(SetProperty("visible", False, Path(("Grid",))))

    @staticmethod
    def camera_commands(eye, target):
        """The two meshcat commands that put the camera at `eye` looking at `target` (world frame)."""
        e = np.subtract(eye, target)
        return [
            SetTransform(tf.translation_matrix(target), Path(("Cameras", "default"))),
            SetProperty(
                "position",
                [float(e[0]), float(e[2]), float(-e[1])],
                Path(("Cameras", "default", "rotated", "<object>")),
            ),
        ]

    # ------------------------------------------------------------ drawing toolkit data
    def points(self, name: str, xyz, rgb, size: float = 0.006, keep: bool = False) -> None:
        xyz = np.asarray(xyz, np.float32)
        if len(xyz) == 0:
            return
        self.set_object(
            name, g.PointsGeometry(xyz.T, np.asarray(rgb, np.float32).T), g.PointsMaterial(size=size), keep=keep
        )

    def cloud(self, name: str, xyz, labels, size: float = 0.006, keep: bool = False) -> None:
        """A point cloud coloured by segment: each object in its mesh's colour (once world() has drawn
        it), the kitchen grey."""
        labels = np.asarray(labels)
        rgb = segment_colors(labels)
        for k, c in self.segment_rgb.items():
            rgb[labels == k] = c
        self.points(name, xyz, rgb, size, keep)

    def mark(self, label: str, rgb, style: str = "points") -> None:
        """A legend entry: what a colour (and style: points, mesh, wire, bar) stands for."""
        self.legend[label] = (rgb if isinstance(rgb, str) else css(rgb), style)

    def world(self, world, name: str = "world", keep: bool = True, names: dict | None = None) -> None:
        """Every MuJoCo geom of a World at its current pose: kitchen, objects, Panda links. The objects
        join the legend under `names` (segment id -> name; default the simulator's own names)."""
        import mujoco

        m = world.model
        for gi in range(m.ngeom):
            kind, lab = m.geom_type[gi], world.geom_label[gi]
            group = "robot" if lab < 0 else ("objects" if lab > 0 else "kitchen")
            if kind == mujoco.mjtGeom.mjGEOM_PLANE:
                continue
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                geom = g.Box(2 * m.geom_size[gi])
            elif kind == mujoco.mjtGeom.mjGEOM_MESH:
                mid = m.geom_dataid[gi]
                v0, nv = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
                f0, nf = m.mesh_faceadr[mid], m.mesh_facenum[mid]
                geom = g.TriangularMeshGeometry(m.mesh_vert[v0 : v0 + nv], m.mesh_face[f0 : f0 + nf])
            else:
                continue
            rgba = m.geom_rgba[gi]
            color = int(rgba[0] * 255) << 16 | int(rgba[1] * 255) << 8 | int(rgba[2] * 255)
            self.set_object(f"{name}/{group}/g{gi}", geom, g.MeshLambertMaterial(color=color), keep=keep)
            self.set_transform(f"{name}/{group}/g{gi}", self._geom_pose(world, gi))
        self.first_world = getattr(self, "first_world", None) or world  # the start page's thumbnail
        if name == "world":
            for k, obj in enumerate(world.spec.objects, start=1):
                self.segment_rgb[k] = np.asarray(obj.rgba[:3], np.float32)
                label = (names or {}).get(k, obj.name.replace("_", " "))
                self.mark(f"{k}: {label}", obj.rgba, "mesh")
            self.mark("the kitchen (cloud)", PALETTE[0], "points")

    def task(self, names: dict, query: int, anchor: int, goal: tuple) -> None:
        """Mark the query and the anchor in the legend and write the goal out, e.g. "put the sauce
        bottle left of the cookie box". names: segment id -> name."""
        q, a = names[query].replace("_", " "), names[anchor].replace("_", " ")
        words = " and ".join(g.replace("_", " ") for g in goal)
        self.goal = f"put the {q} {words} the {a}"
        for k, role in ((query, "query"), (anchor, "anchor")):
            for label in list(self.legend):
                if label.startswith(f"{k}: ") and "(" not in label:
                    self.legend[f"{label} ({role})"] = self.legend.pop(label)

    @staticmethod
    def _geom_pose(world, gi):
        T = np.eye(4)
        T[:3, :3] = world.data.geom_xmat[gi].reshape(3, 3)
        T[:3, 3] = world.data.geom_xpos[gi]
        return T

    def animate_world(self, world, qpos_frames: list, name: str = "world") -> None:
        """Play a recorded sequence of qpos (robot and objects, one every 1/FPS simulated seconds) as the
        current step's animation, in simulated time."""
        import mujoco
        from meshcat.animation import AnimationTrack
        from scipy.spatial.transform import Rotation

        saved = world.data.qpos.copy()
        moving = [
            gi for gi in range(world.model.ngeom) if world.geom_label[gi] != 0 and world.model.geom_type[gi] in (6, 7)
        ]
        pos, mat = np.empty((len(qpos_frames), len(moving), 3)), np.empty((len(qpos_frames), len(moving), 9))
        for f, q in enumerate(qpos_frames):
            world.data.qpos[:] = q
            mujoco.mj_kinematics(world.model, world.data)
            pos[f], mat[f] = world.data.geom_xpos[moving], world.data.geom_xmat[moving]
        quat = Rotation.from_matrix(mat.reshape(-1, 3, 3)).as_quat().reshape(len(qpos_frames), len(moving), 4)
        frames = list(range(self.steps[-1].first, self.steps[-1].first + len(qpos_frames)))  # (x, y, z, w): three.js's
        for n, gi in enumerate(moving):
            path = self._path(f"{name}/{'robot' if world.geom_label[gi] < 0 else 'objects'}/g{gi}")
            clip = self.anim.clips.setdefault(path, _clip())
            for prop, kind, values in (("position", "vector3", pos[:, n]), ("quaternion", "quaternion", quat[:, n])):
                track = clip.tracks.setdefault(prop, AnimationTrack(prop, kind))
                track.frames += frames  # later than any frame of the steps before: a step's frames follow theirs
                track.values += values.tolist()
        world.data.qpos[:] = saved
        mujoco.mj_forward(world.model, world.data)
        self.steps[-1].frames = max(self.steps[-1].frames, len(qpos_frames))

    # ------------------------------------------------------------ steps, narration, pictures
    def step(self, title: str, camera: tuple | None = None) -> None:
        """Start a new step: what is drawn next belongs to it. camera: (eye, target) it frames (see
        `framing`), or None to keep the view."""
        if self.steps and self.wait_steps:
            print(
                f"[step {len(self.steps)}: {self.steps[-1].title}] press Enter for the next step ",
                end="",
                file=sys.stderr,
            )
            sys.stderr.flush()  # the prompt on stderr: stdout stays the command's own (its --json)
            if not sys.stdin.readline():  # standard input ended (a pipe, a closed terminal): go on without waiting
                print("standard input ended: the remaining steps run without waiting", file=sys.stderr)
                self.wait_steps = False
        first = self.steps[-1].first + self.steps[-1].frames if self.steps else 0
        self.steps.append(Step(title, first, int(STEP_SECONDS * FPS), camera, origin=_caller_line()))
        if camera is not None and self.server is not None:  # the live view follows the step's framing
            for cmd in self.camera_commands(*camera):
                self._send(cmd)
        print(f"step {len(self.steps)}: {title}", file=sys.stderr, flush=True)

    def note(self, text: str) -> None:
        """Narration: kept with the current step (or before the first) and shown in the page."""
        (self.steps[-1].notes if self.steps else self.intro).append(("text", str(text)))

    def table(self, caption, header, rows):
        """A table kept with the current step and shown in the page."""
        (self.steps[-1].notes if self.steps else self.intro).append(
            ("table", caption, list(header), [list(r) for r in rows])
        )

    def image(self, caption: str, png_path: str) -> None:
        """A picture (a PNG file) kept with the current step and shown in the page."""
        with open(png_path, "rb") as fh:
            data = base64.b64encode(fh.read()).decode()
        (self.steps[-1].notes if self.steps else self.intro).append(("image", caption, data))

    @property
    def n_frames(self):
        return self.steps[-1].first + self.steps[-1].frames if self.steps else 1

    def _visibility_animation(self):
        end = self.n_frames - 1
        for name, s in self.layers.items():
            if s is None:
                continue
            clip = self.anim.clips.setdefault(self._path(name), _clip())
            first, last = self.steps[s].first, self.steps[s].first + self.steps[s].frames - 1
            if first > 0:
                clip.set_property(0, "visible", "boolean", False)
            clip.set_property(first, "visible", "boolean", True)
            if last + 1 <= end:
                clip.set_property(last + 1, "visible", "boolean", False)
            clip.set_property(end, "visible", "boolean", last >= end)
        for clip in self.anim.clips.values():  # make every track span the whole timeline
            for t in clip.tracks.values():
                if t.frames and t.frames[-1] < end:
                    t.set_property(end, t.values[-1])

    def commands(self):
        """Every command of the recorded scene (base64 msgpack), the animation included, in tree order."""
        from meshcat.servers.tree import walk

        self._visibility_animation()
        for name, st in self.layers.items():  # open the page on the first step: later steps start hidden
            if st is not None and self.steps[st].first > 0:
                self._send(SetProperty("visible", False, self._path(name)))
        if self.anim.clips:
            self._send(SetAnimation(self.anim, play=False, repetitions=1))
        out = []
        for node in walk(self.tree):
            for blob in [node.object, *node.properties, node.transform, node.animation]:
                if blob is not None:
                    out.append(base64.b64encode(blob).decode())
        return out

    def recording(self) -> Recording:
        """What the page shows: the title, the goal, the narration, the steps, the legend and every
        command of the recorded scene."""
        return Recording(self.title, self.goal, list(self.intro), list(self.steps), dict(self.legend), self.commands())


def _ext(o):
    """meshcat's typed arrays (umsgpack.Ext) as msgpack's own ExtType."""
    if isinstance(o, umsgpack.Ext):
        return msgpack.ExtType(o.type, o.data)
    raise TypeError(f"cannot pack {type(o).__name__}")


def pack(data) -> bytes:
    """A lowered meshcat command as msgpack bytes: the bytes umsgpack.packb gives, by msgpack's C packer."""
    return msgpack.packb(data, default=_ext)


def _clip():
    from meshcat.animation import AnimationClip

    return AnimationClip(fps=FPS)
