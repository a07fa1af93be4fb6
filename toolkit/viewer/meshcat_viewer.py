"""The browser viewer: meshcat scenes drawn from the toolkit's own data, step by step.

Two forms of playback:
  live      a meshcat server we start on 127.0.0.1 (our own subprocess, stopped by its pid);
            with step=True the viewer waits for Enter between steps;
  recorded  every step is one animation frame; `save_html` writes one self-contained page
            (meshcat's viewer script inlined, the scene as embedded commands) to scrub offline.
The same commands feed both, so the page shows what the live view showed.  Layers have
stable paths ("world/kitchen", "cloud/scene", "plan/iter0/samples", ...) to toggle in meshcat's controls.
"""

import base64
import os
import signal
import socket
import subprocess
import sys

import numpy as np
import umsgpack
from meshcat import geometry as g
from meshcat import transformations as tf
from meshcat.animation import Animation
from meshcat.commands import Delete, SetAnimation, SetObject, SetProperty, SetTransform
from meshcat.path import Path
from meshcat.servers.tree import SceneTree, find_node, walk

PALETTE = np.array(
    [
        [0.62, 0.62, 0.62],
        [0.90, 0.10, 0.10],
        [0.10, 0.45, 0.95],
        [0.10, 0.75, 0.20],
        [0.95, 0.60, 0.05],
        [0.60, 0.20, 0.85],
        [0.05, 0.80, 0.80],
        [0.95, 0.30, 0.65],
        [0.55, 0.35, 0.10],
        [0.70, 0.80, 0.10],
    ]
)


def segment_colors(labels):
    """RGB in [0, 1] per point: grey for the static scene (0), a palette colour per object id."""
    labels = np.asarray(labels)
    return PALETTE[np.where(labels <= 0, 0, (labels - 1) % (len(PALETTE) - 1) + 1)]


def score_colors(scores):
    """Red (low) -> yellow -> green (high) for scores in [0, 1]."""
    s = np.clip(np.asarray(scores, float), 0, 1)[:, None]
    return np.concatenate([np.clip(2 - 2 * s, 0, 1), np.clip(2 * s, 0, 1), 0.1 * np.ones_like(s)], 1)


def _free_port(start):
    for p in range(start, start + 100):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", p))
                return p
            except OSError:
                continue
    raise RuntimeError(f"no free port from {start}")


class Viewer:
    def __init__(self, live=False, port=7000, step=False, title="toolkit"):
        self.tree, self.title = SceneTree(), title
        self.live, self.wait_steps = live, step and live
        self.proc, self.socket, self.url = None, None, None
        self.steps = []  # (title, first frame, n frames)
        self.layers = {}  # path -> step index (None: always visible)
        self.anim = Animation(default_framerate=2)
        self.frame = 0
        if live:
            self._start_server(port)

    # ------------------------------------------------------------ server (live mode)
    def _start_server(self, port):
        import zmq

        web, zport = _free_port(port), _free_port(port + 1000)
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-u",
                "-m",
                "toolkit.viewer.server",
                "--web-port",
                str(web),
                "--zmq-port",
                str(zport),
                "--parent",
                str(os.getpid()),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
        )
        lines = [self.proc.stdout.readline().decode().strip() for _ in range(2)]
        if self.proc.poll() is not None or not lines[1].startswith("web_url="):
            self.close()
            raise RuntimeError("the meshcat server did not start")
        self.url = lines[1].split("=", 1)[1]
        self.socket = zmq.Context.instance().socket(zmq.REQ)
        self.socket.connect(f"tcp://127.0.0.1:{zport}")
        print(f"meshcat viewer: {self.url}", file=sys.stderr, flush=True)

    def close(self):
        """Stop the server we started (by its own pid)."""
        if self.socket is not None:
            self.socket.close(linger=0)
            self.socket = None
        if self.proc is not None:
            if self.proc.poll() is None:
                os.kill(self.proc.pid, signal.SIGTERM)
                try:
                    self.proc.wait(5)
                except subprocess.TimeoutExpired:
                    os.kill(self.proc.pid, signal.SIGKILL)
                    self.proc.wait()
            self.proc = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ commands
    def _send(self, cmd):
        data = cmd.lower()
        packed = umsgpack.packb(data)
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
        if self.socket is not None:
            self.socket.send_multipart([data["type"].encode(), data["path"].encode(), packed])
            self.socket.recv()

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

    def look_at(self, eye=(0.05, -1.0, 1.25), target=(0.5, 0.0, 0.0)):
        """Place meshcat's camera (world frame, z up) and hide the grid."""
        T = tf.translation_matrix(target)
        self._send(SetTransform(T, Path(("Cameras", "default"))))
        e = np.subtract(eye, target)
        self._send(
            SetProperty(
                "position",
                [float(e[0]), float(e[2]), float(-e[1])],
                Path(("Cameras", "default", "rotated", "<object>")),
            )
        )
        self._send(SetProperty("visible", False, Path(("Grid",))))

    # ------------------------------------------------------------ drawing toolkit data
    def points(self, name, xyz, rgb, size=0.006, keep=False):
        xyz = np.asarray(xyz, np.float32)
        if len(xyz) == 0:
            return
        self.set_object(
            name, g.PointsGeometry(xyz.T, np.asarray(rgb, np.float32).T), g.PointsMaterial(size=size), keep=keep
        )

    def cloud(self, name, xyz, labels, size=0.006, keep=False):
        """A point cloud coloured by segment id."""
        self.points(name, xyz, segment_colors(labels), size, keep)

    def world(self, world, name="world", keep=True):
        """Every MuJoCo geom of a World at its current pose: kitchen, objects, Panda links."""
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

    @staticmethod
    def _geom_pose(world, gi):
        T = np.eye(4)
        T[:3, :3] = world.data.geom_xmat[gi].reshape(3, 3)
        T[:3, 3] = world.data.geom_xpos[gi]
        return T

    def animate_world(self, world, qpos_frames, name="world"):
        """Play a recorded sequence of qpos (robot and objects) as animation frames of the current step."""
        import mujoco

        saved = world.data.qpos.copy()
        moving = [
            gi for gi in range(world.model.ngeom) if world.geom_label[gi] != 0 and world.model.geom_type[gi] in (6, 7)
        ]
        start = self.frame
        for f, q in enumerate(qpos_frames):
            world.data.qpos[:] = q
            mujoco.mj_kinematics(world.model, world.data)
            for gi in moving:
                group = "robot" if world.geom_label[gi] < 0 else "objects"
                T = self._geom_pose(world, gi)
                clip_path = self._path(f"{name}/{group}/g{gi}")
                self.anim.clips.setdefault(clip_path, _clip())
                self.anim.clips[clip_path].set_property(start + f, "position", "vector3", T[:3, 3].tolist())
                self.anim.clips[clip_path].set_property(
                    start + f,
                    "quaternion",
                    "quaternion",
                    np.r_[tf.quaternion_from_matrix(T)[1:], tf.quaternion_from_matrix(T)[0]].tolist(),
                )
        world.data.qpos[:] = saved
        mujoco.mj_forward(world.model, world.data)
        self.steps[-1] = (self.steps[-1][0], self.steps[-1][1], max(self.steps[-1][2], len(qpos_frames)))
        self.frame = start + len(qpos_frames) - 1

    # ------------------------------------------------------------ steps
    def step(self, title):
        """Start a new step: what is drawn next belongs to it (one animation frame in the page)."""
        if self.steps:
            self.frame += 1
            if self.wait_steps:
                try:
                    input(f"[step {len(self.steps)}: {self.steps[-1][0]}] press Enter for the next step ")
                except EOFError:  # standard input ended (a pipe, a closed terminal): go on without waiting
                    print("standard input ended: the remaining steps run without waiting", file=sys.stderr)
                    self.wait_steps = False
        self.steps.append((title, self.frame, 1))
        print(f"step {len(self.steps)}: {title}", file=sys.stderr, flush=True)

    def _visibility_animation(self):
        for name, s in self.layers.items():
            if s is None:
                continue
            clip = self.anim.clips.setdefault(self._path(name), _clip())
            first, n = self.steps[s][1], self.steps[s][2]
            last = first + n - 1
            if first > 0:
                clip.set_property(0, "visible", "boolean", False)
            clip.set_property(first, "visible", "boolean", True)
            if last + 1 <= self.frame:
                clip.set_property(last + 1, "visible", "boolean", False)
            clip.set_property(self.frame, "visible", "boolean", last >= self.frame)
        for clip in self.anim.clips.values():  # make every track span the whole timeline
            for t in clip.tracks.values():
                if t.frames and t.frames[-1] < self.frame:
                    t.set_property(self.frame, t.values[-1])

    @property
    def n_frames(self):
        return self.frame + 1

    def html(self):
        """The recorded session as one self-contained HTML page."""
        from meshcat.servers.zmqserver import VIEWER_ROOT

        self._visibility_animation()
        for name, st in self.layers.items():  # open the page on frame 0: later steps start hidden
            if st is not None and self.steps[st][1] > 0:
                self._send(SetProperty("visible", False, self._path(name)))
        if self.anim.clips:
            self._send(SetAnimation(self.anim, play=False, repetitions=1))
        cmds = []
        for node in walk(self.tree):
            for blob in [node.object, *node.properties, node.transform, node.animation]:
                if blob is not None:
                    cmds.append(base64.b64encode(blob).decode())
        js = open(os.path.join(VIEWER_ROOT, "main.min.js")).read()
        steps = "".join(f"<li>frame {f}: {t}</li>" for t, f, n in self.steps)
        return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{self.title}</title>
<style>body{{margin:0}} #meshcat-pane{{width:100vw;height:100vh;overflow:hidden}}
#steps{{position:absolute;left:8px;bottom:8px;background:rgba(255,255,255,.85);font:13px sans-serif;
padding:6px 10px;max-height:40vh;overflow:auto}}</style></head>
<body><div id="meshcat-pane"></div>
<div id="steps"><b>{self.title}</b> &mdash; {len(self.steps)} steps, {self.n_frames} frames
(Animations panel: scrub the time slider)<ol>{steps}</ol></div>
<script>{js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = {cmds!r};
function b64(s){{var b=atob(s),a=new Uint8Array(b.length);for(var i=0;i<b.length;i++)a[i]=b.charCodeAt(i);return a;}}
for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(b64(commands[i]));
</script></body></html>"""

    def save_html(self, path):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        text = self.html()
        with open(path, "w") as f:
            f.write(text)
        return path


def _clip():
    from meshcat.animation import AnimationClip

    return AnimationClip(fps=2)
