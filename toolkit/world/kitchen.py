"""The kitchen, composed with dm_control.mjcf: counter, cabinet, top drawer, large box.

Static parts are fixed geoms named `static/<part>`; their segment id is 0
and their part id is their index in STATIC_PARTS.
"""

import numpy as np
from dm_control import mjcf

from .. import config as C

COUNTER_THICK = 0.04  # our choice: the counter's slab (m)
CABINET_HEIGHT = 0.8  # our choice: the cabinet under the counter
DRAWER_Y = (-0.58, -0.10)  # our choice: the top drawer sits to the robot's right, 48 cm wide
DRAWER_OPEN_X = (-0.08, 0.30)  # our choice: the open drawer pulled toward the robot, 31 cm of it out from the counter
DRAWER_CLOSED_X = (0.27, 0.65)
DRAWER_DEPTH = 0.11  # our choice: interior depth of the drawer (m)
DRAWER_TOP_Z = -0.06  # our choice: top rim of the drawer, below the counter top
BIG_BOX_SIZE = (0.22, 0.30, 0.20)  # our choice: Table 3's "large box" (m)
BIG_BOX_XY = (0.62, 0.0)

STATIC_PARTS = ("floor", "counter", "cabinet", "drawer", "big_box")


def _add_box(body, part, lo, hi, rgba):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    n = sum(1 for g in body.find_all("geom") if g.name and g.name.startswith(part))
    body.add(
        "geom",
        name=f"{part}_{n}",
        type="box",
        pos=(lo + hi) / 2,
        size=(hi - lo) / 2,
        rgba=rgba,
        friction=(1.0, 0.005, 0.0001),
    )


def drawer_box(open_):
    """(x0, x1), (y0, y1), (z_floor, z_rim) of the drawer's interior."""
    x0, x1 = DRAWER_OPEN_X if open_ else DRAWER_CLOSED_X
    return (x0 + 0.01, x1 - 0.01), (DRAWER_Y[0] + 0.01, DRAWER_Y[1] - 0.01), (DRAWER_TOP_Z - DRAWER_DEPTH, DRAWER_TOP_Z)


def seen_drawer_box():
    """The open drawer's interior (drawer_box) cut to the part out from under the counter, which
    the camera sees."""
    (x0, x1), ys, zs = drawer_box(True)
    return (x0, min(x1, C.COUNTER_X[0] - 0.01)), ys, zs


def big_box_box():
    """(x0, x1), (y0, y1), (z_bottom, z_top) of the large box, standing on the counter."""
    (sx, sy, sz), (bx, by) = BIG_BOX_SIZE, BIG_BOX_XY
    return (bx - sx / 2, bx + sx / 2), (by - sy / 2, by + sy / 2), (C.COUNTER_TOP_Z, C.COUNTER_TOP_Z + sz)


def build_kitchen(drawer_open=False, big_box=False):
    """An mjcf.RootElement with the floor, counter, cabinet, drawer and optional large box."""
    root = mjcf.RootElement(model="kitchen")
    root.compiler.angle = "radian"
    root.option.timestep = C.TIMESTEP
    root.option.cone = "elliptic"
    root.option.integrator = "implicitfast"  # stable with stiff position servos
    root.option.flag.multiccd = "enable"  # several contacts between convex meshes: stable stacks
    root.option.impratio = 10  # our choice: stiffer friction cones so grasps hold
    root.visual.headlight.ambient = (0.45, 0.45, 0.45)
    root.visual.headlight.diffuse = (0.5, 0.5, 0.5)
    root.visual.map.znear = 0.01
    wb = root.worldbody
    wb.add("light", pos=(0.3, 0.0, 2.0), dir=(0, 0, -1), diffuse=(0.5, 0.5, 0.5))
    z_floor = C.COUNTER_TOP_Z - CABINET_HEIGHT
    wb.add("geom", name="floor_0", type="plane", pos=(0, 0, z_floor), size=(3, 3, 0.1), rgba=(0.55, 0.5, 0.45, 1))
    (cx0, cx1), (cy0, cy1), top = C.COUNTER_X, C.COUNTER_Y, C.COUNTER_TOP_Z
    wood, white = (0.72, 0.6, 0.45, 1), (0.9, 0.9, 0.88, 1)
    _add_box(wb, "counter", (cx0, cy0, top - COUNTER_THICK), (cx1, cy1, top), wood)
    # cabinet: a solid block below the drawer slot, and side posts around the slot
    slot_bottom = DRAWER_TOP_Z - DRAWER_DEPTH - 0.02
    _add_box(wb, "cabinet", (cx0, cy0, z_floor), (cx1, cy1, slot_bottom), white)
    _add_box(wb, "cabinet", (cx0, cy0, slot_bottom), (cx1, DRAWER_Y[0] - 0.005, top - COUNTER_THICK), white)
    _add_box(wb, "cabinet", (cx0, DRAWER_Y[1] + 0.005, slot_bottom), (cx1, cy1, top - COUNTER_THICK), white)
    # drawer: floor and four walls
    x0, x1 = DRAWER_OPEN_X if drawer_open else DRAWER_CLOSED_X
    y0, y1 = DRAWER_Y
    zf, zr, t = DRAWER_TOP_Z - DRAWER_DEPTH, DRAWER_TOP_Z, 0.01
    grey = (0.8, 0.78, 0.72, 1)
    _add_box(wb, "drawer", (x0, y0, zf - t), (x1, y1, zf), grey)
    _add_box(wb, "drawer", (x0, y0, zf), (x0 + t, y1, zr), grey)
    _add_box(wb, "drawer", (x1 - t, y0, zf), (x1, y1, zr), grey)
    _add_box(wb, "drawer", (x0, y0, zf), (x1, y0 + t, zr), grey)
    _add_box(wb, "drawer", (x0, y1 - t, zf), (x1, y1, zr), grey)
    if big_box:
        (x0, x1), (y0, y1), (z0, z1) = big_box_box()
        _add_box(wb, "big_box", (x0, y0, z0), (x1, y1, z1), (0.6, 0.45, 0.3, 1))
    return root


def look_at_xyaxes(pos, target):
    """MuJoCo camera xyaxes (right, up) for a camera at pos looking at target."""
    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    right = np.cross(f, (0, 0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    return np.r_[right, up]
