"""The Franka Panda from example-robot-data's URDF, for MuJoCo and placo alike.

MuJoCo compiles the URDF (collision STL meshes, finger boxes); we then turn
MuJoCo 4's <frame> elements (from fixed joints) into plain body children so
dm_control.mjcf can attach the robot to the kitchen, and add position
actuators on the 7 arm joints and the two fingers.
"""

import functools
import os
import re
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

from .. import config

PANDA_HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)  # the standard Franka ready pose
PANDA_KP = (4500, 4500, 3500, 3500, 2000, 2000, 2000)  # our choice: position gains (N m / rad)
PANDA_KV = (450, 450, 350, 350, 200, 200, 200)  # our choice: damping gains
FINGER_KP = 1500.0  # our choice: finger position gain (N / m)
GRIP_FORCE = 35.0  # our choice: the grip force is capped at 35 N a finger (Franka Hand: 70 N continuous grasp force)
PAD_CONTACT = {  # our choice: the finger pads' contacts, which win over the objects' (priority 2)
    "priority": "2",
    "condim": "4",  # torsional friction: a held object does not spin about the closing line
    "friction": "1 0.005 0.0001",  # the objects' sliding and torsional friction
    "solref": "0.004 1",  # stiff (twice the time step): MuJoCo's contact stiffness scales with the mass, so a
    "solimp": "0.95 0.99 0.001",  # 13 g cup squeezed by the objects' softer contacts lets the pads sink in
}
ARMATURE = 0.1  # our choice: joint armature for stable tracking

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
HAND_OFFSET = 0.107  # URDF: panda_joint8, link7 -> link8 -> hand
TCP_OFFSET = 0.1034  # URDF: panda_hand -> panda_hand_tcp


def description_dir():
    """Folder of example-robot-data's panda_description."""
    import site

    candidates = []
    for sp in site.getsitepackages() + [site.getusersitepackages()]:
        candidates.append(os.path.join(sp, "cmeel.prefix/share/example-robot-data/robots/panda_description"))
    for c in candidates:
        if os.path.isdir(c):
            return c
    raise FileNotFoundError("example-robot-data's panda_description not found; pip install example-robot-data")


def urdf_path():
    """The URDF both MuJoCo and placo load."""
    return os.path.join(description_dir(), "urdf", "panda.urdf")


def resolved_urdf_text(drop_visual=True):
    """The URDF with package:// mesh paths made absolute."""
    text = open(urdf_path()).read()
    if drop_visual:
        text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    return text.replace("package://example-robot-data/robots/panda_description/", description_dir() + "/")


def _quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def _rotate(q, v):
    qv = _quat_mul(_quat_mul(q, [0.0, *v]), [q[0], -q[1], -q[2], -q[3]])
    return qv[1:]


def _vec(el, key, default):
    return np.array([float(s) for s in el.get(key).split()]) if el.get(key) else np.array(default, float)


def _flatten_frames(parent):
    """Replace every <frame pos quat> under `parent` by its children, transforms composed."""
    for child in list(parent):
        _flatten_frames(child)
    for i, child in reversed(list(enumerate(parent))):
        if child.tag != "frame":
            continue
        fp, fq = _vec(child, "pos", [0, 0, 0]), _vec(child, "quat", [1, 0, 0, 0])
        parent.remove(child)
        for k, grand in enumerate(list(child)):
            p, q = _vec(grand, "pos", [0, 0, 0]), _vec(grand, "quat", [1, 0, 0, 0])
            grand.set("pos", " ".join(f"{v:.9g}" for v in fp + _rotate(fq, p)))
            grand.set("quat", " ".join(f"{v:.9g}" for v in _quat_mul(fq, q)))
            parent.insert(i + k, grand)


def _pads(world) -> None:
    """The finger bodies' geoms take PAD_CONTACT."""
    for b in world.iter("body"):
        if "finger" in b.get("name"):
            for g in b.findall("geom"):
                g.attrib.update(PAD_CONTACT)


@functools.lru_cache(maxsize=1)
def panda_mjcf_xml():
    """MJCF text of the Panda: URDF compiled by MuJoCo, frames flattened, actuators added."""
    import mujoco

    text = resolved_urdf_text()
    text = text.replace(
        '<robot name="panda">',
        '<robot name="panda"><mujoco><compiler discardvisual="false" strippath="false"/></mujoco>',
        1,
    )
    model = mujoco.MjModel.from_xml_string(text)
    with tempfile.TemporaryDirectory(prefix="panda_") as folder:  # MuJoCo writes its XML to a file only
        path = os.path.join(folder, "panda.xml")
        mujoco.mj_saveLastXML(path, model)
        root = ET.parse(path).getroot()
    world = root.find("worldbody")
    _flatten_frames(world)
    # Hand and TCP frames as sites on link7 (URDF: link7 -z 0.107-> link8 -rotz(-pi/4)-> hand -z 0.1034-> tcp)
    link7 = world.find(".//body[@name='panda_link7']")
    hq = f"{np.cos(-np.pi / 8):.9g} 0 0 {np.sin(-np.pi / 8):.9g}"
    ET.SubElement(link7, "site", name="hand", pos=f"0 0 {HAND_OFFSET}", quat=hq, size="0.005")
    ET.SubElement(link7, "site", name="tcp", pos=f"0 0 {HAND_OFFSET + TCP_OFFSET}", quat=hq, size="0.005")
    for b in world.iter("body"):
        b.set("gravcomp", "1")  # gravity compensation, as the real Panda's controller does
    for j in world.iter("joint"):
        j.set("armature", str(ARMATURE))
        j.set("damping", "1.0" if "finger" not in j.get("name") else "5.0")
    # the two fingers: the URDF's mimic joint is an equality constraint (kept: the Franka Hand's
    # fingers are mechanically coupled, so the grip centres the object), each finger a servo
    act = ET.SubElement(root, "actuator")
    for name, kp, kv in zip(ARM_JOINTS, PANDA_KP, PANDA_KV):
        ET.SubElement(act, "position", name=name, joint=name, kp=str(kp), kv=str(kv))
    for name in FINGER_JOINTS:
        ET.SubElement(
            act,
            "position",
            name=name,
            joint=name,
            kp=str(FINGER_KP),
            kv="10",
            ctrlrange=f"{-config.GRIP_SQUEEZE} 0.04",
            forcerange=f"{-GRIP_FORCE} {GRIP_FORCE}",
        )
    for g in world.iter("geom"):
        g.set("rgba", "0.92 0.92 0.95 1")
    _pads(world)
    # meshes: keep absolute file paths
    return ET.tostring(root, encoding="unicode")


def joint_limits():
    """(7, 2) arm joint limits from the URDF."""
    text = open(urdf_path()).read()
    lims = []
    for name in ARM_JOINTS:
        block = text.split(f'<joint name="{name}"')[1].split("</joint>")[0]
        lo = float(re.search(r'lower="([-\d.e]+)"', block).group(1))
        hi = float(re.search(r'upper="([-\d.e]+)"', block).group(1))
        lims.append((lo, hi))
    return np.array(lims)


def velocity_limits():
    """(7,) arm joint velocity limits from the URDF (rad/s)."""
    text = open(urdf_path()).read()
    return np.array(
        [float(re.search(r'velocity="([-\d.e]+)"', text.split(f'<joint name="{n}"')[1]).group(1)) for n in ARM_JOINTS]
    )


def placo_robot():
    """placo's RobotWrapper on the very URDF MuJoCo compiled (package:// resolved via ROS_PACKAGE_PATH)."""
    import placo

    share = os.path.dirname(os.path.dirname(os.path.dirname(description_dir())))  # .../cmeel.prefix/share
    paths = os.environ.get("ROS_PACKAGE_PATH", "")
    if share not in paths.split(":"):
        os.environ["ROS_PACKAGE_PATH"] = share + (":" + paths if paths else "")
    return placo.RobotWrapper(urdf_path(), placo.Flags.ignore_collisions)
