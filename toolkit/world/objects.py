"""Object meshes made with trimesh: training families and the held-out YCB-like set.

Every object is an ObjectSpec: one or more convex-ish parts (MuJoCo collides
with each part's convex hull), in the object frame whose origin is the centre
of the object's base, z up.
"""

import struct
from dataclasses import dataclass

import numpy as np
import trimesh
from dm_control import mjcf

MESH_SECTIONS = 24  # our choice: facets around a solid of revolution

FAMILIES = ("mug", "bowl", "bottle", "box", "cylinder", "can")
HELD_OUT = (
    "sauce_bottle",
    "cookie_box",
    "red_mug",
    "juice_carton",
    "macaroni_box",
    "parmesan_can",
    "mustard_bottle",
    "large_pitcher",
)
FLAT_TOPPED = ("box", "cylinder", "can")  # families other objects may be stacked on
FLAT_TOPPED_HELD_OUT = ("cookie_box", "juice_carton", "macaroni_box", "parmesan_can")  # held-out ones (dense layout)


@dataclass
class ObjectSpec:
    name: str
    family: str
    parts: list  # list of trimesh.Trimesh, object frame, base at z=0
    rgba: tuple
    mass: float  # kg
    friction: float = 1.0  # our choice: rubbery sliding friction for stable grasps
    rolling: float = 0.0  # rolling friction (m): 0 for rigid shapes; soft ones (fruit) flatten and stop rolling

    @property
    def mesh(self):
        """All parts as one mesh (for predicates and drawing)."""
        return trimesh.util.concatenate(self.parts)

    @property
    def extents(self):
        lo, hi = self.mesh.bounds
        return hi - lo

    @property
    def footprint_radius(self) -> float:
        """Half the diagonal of the mesh's xy bounding box: a circle that holds its footprint at any yaw."""
        lo, hi = self.mesh.bounds
        return 0.5 * float(np.hypot(hi[0] - lo[0], hi[1] - lo[1]))

    @property
    def height(self):
        return float(self.mesh.bounds[1, 2])


def add_mesh(asset, name: str, part: trimesh.Trimesh):
    """A convex part as an MJCF mesh asset.  A part whose vertices are float32 numbers (the YCB
    scans' parts) goes as a binary .msh file, which MuJoCo reads into the very same model faster
    than the XML text of thousands of numbers; other parts (float64) go as text, every digit kept."""
    v = np.asarray(part.vertices)
    if np.array_equal(v.astype(np.float32), v):
        f = np.asarray(part.faces, np.int32)
        blob = struct.pack("4i", len(v), 0, 0, len(f)) + v.astype(np.float32).tobytes() + f.tobytes()
        return asset.add("mesh", name=name, file=mjcf.Asset(blob, ".msh"))
    return asset.add("mesh", name=name, vertex=v.ravel(), face=part.faces.ravel())


def narrowest_width(vertices) -> float:
    """A mesh's narrowest horizontal width (m): its footprint's extent, least over directions 5
    degrees apart (what a parallel gripper closing horizontally must span at the least)."""
    xy = trimesh.convex.convex_hull(np.asarray(vertices, float)).vertices[:, :2]
    angles = np.deg2rad(np.arange(0, 180, 5))
    spans = xy @ np.stack([np.cos(angles), np.sin(angles)])
    return float((spans.max(0) - spans.min(0)).min())


def _revolve(profile):
    """Solid of revolution of a (r, z) profile, closed at the axis."""
    return trimesh.creation.revolve(np.asarray(profile, float), sections=MESH_SECTIONS)


def _box(sx, sy, sz):
    m = trimesh.creation.box((sx, sy, sz))
    m.apply_translation((0, 0, sz / 2))
    return m


def _cylinder(r, h):
    return _revolve([(0, 0), (r, 0), (r, h), (0, h)])


def _cup(r, h, wall=0.006, base=0.008):
    """An open cup (mug body, pitcher)."""
    return _revolve([(0, 0), (r, 0), (r, h), (r - wall, h), (r - wall, base), (0, base)])


def _cup_walls(r, h, wall=0.006, base=0.008, n=12):
    """An open cup as convex pieces (a base disk and n wall slabs), so a finger fits inside it
    in MuJoCo, which collides with each piece's convex hull.  Used by the held-out mug and pitcher."""
    parts = [_cylinder(r, base)]
    chord = 2 * r * np.tan(np.pi / n) * 1.02
    for k in range(n):
        a = 2 * np.pi * k / n
        slab = trimesh.creation.box((wall, chord, h - base))
        slab.apply_transform(trimesh.transformations.rotation_matrix(a, (0, 0, 1)))
        slab.apply_translation(((r - wall / 2) * np.cos(a), (r - wall / 2) * np.sin(a), base + (h - base) / 2))
        parts.append(slab)
    return parts


def _handle(r, h, thick=0.012):
    """A mug handle: a loop of four boxes on the +x side (ring of small convex parts)."""
    width, reach = 0.018, 0.028 + 0.1 * r
    top, bot = 0.8 * h, 0.25 * h
    parts = []
    for z in (top, bot):
        b = trimesh.creation.box((reach, width, thick))
        b.apply_translation((r + reach / 2 - 0.003, 0, z))
        parts.append(b)
    v = trimesh.creation.box((thick, width, top - bot + thick))
    v.apply_translation((r + reach - thick / 2, 0, (top + bot) / 2))
    parts.append(v)
    return parts


def _bottle(r, h, neck_r=None):
    neck_r = neck_r or 0.35 * r
    return _revolve([(0, 0), (r, 0), (r, 0.62 * h), (neck_r, 0.82 * h), (neck_r, h), (0, h)])


def _bowl(r, h):
    return _revolve([(0, 0), (0.55 * r, 0), (r, h), (r - 0.006, h), (0.55 * r - 0.004, 0.008), (0, 0.008)])


def _color(rng):
    return tuple(float(c) for c in np.r_[rng.uniform(0.15, 0.95, 3), 1.0])


def make_object(family, rng, name=None):
    """A random training object of `family` (sizes in metres, our choice of ranges)."""
    u = rng.uniform
    if family == "mug":
        r, h = u(0.035, 0.05), u(0.07, 0.11)
        parts, mass = [_cup(r, h)] + _handle(r, h), u(0.2, 0.35)
    elif family == "bowl":
        r, h = u(0.06, 0.09), u(0.04, 0.07)
        parts, mass = [_bowl(r, h)], u(0.15, 0.3)
    elif family == "bottle":
        r, h = u(0.03, 0.045), u(0.15, 0.24)
        parts, mass = [_bottle(r, h)], u(0.25, 0.5)
    elif family == "box":
        parts, mass = [_box(u(0.05, 0.18), u(0.04, 0.12), u(0.03, 0.2))], u(0.1, 0.4)
    elif family == "cylinder":
        parts, mass = [_cylinder(u(0.03, 0.07), u(0.03, 0.15))], u(0.1, 0.4)
    elif family == "can":
        parts, mass = [_cylinder(u(0.032, 0.04), u(0.09, 0.13))], u(0.25, 0.4)
    else:
        raise ValueError(f"unknown object family {family!r}; choose from {', '.join(FAMILIES)}")
    return ObjectSpec(name or family, family, parts, _color(rng), float(mass))


def make_held_out(name):
    """One of the eight held-out objects, with approximate YCB dimensions (Table 3)."""
    if name == "sauce_bottle":
        parts, rgba, mass = [_bottle(0.032, 0.19, 0.014)], (0.8, 0.2, 0.1, 1), 0.35
    elif name == "cookie_box":
        parts, rgba, mass = [_box(0.16, 0.06, 0.21)], (0.85, 0.7, 0.3, 1), 0.4
    elif name == "red_mug":
        parts, rgba, mass = _cup_walls(0.04, 0.08) + _handle(0.04, 0.08), (0.8, 0.1, 0.1, 1), 0.25
    elif name == "juice_carton":
        parts, rgba, mass = [_box(0.07, 0.07, 0.2)], (0.3, 0.7, 0.3, 1), 0.45
    elif name == "macaroni_box":
        parts, rgba, mass = [_box(0.12, 0.045, 0.17)], (0.2, 0.4, 0.9, 1), 0.3
    elif name == "parmesan_can":
        parts, rgba, mass = [_cylinder(0.035, 0.13)], (0.9, 0.9, 0.3, 1), 0.3
    elif name == "mustard_bottle":
        m = _bottle(0.045, 0.19, 0.012)
        m.apply_scale((1.0, 0.65, 1.0))
        parts, rgba, mass = [m], (0.95, 0.85, 0.1, 1), 0.4
    elif name == "large_pitcher":
        parts, rgba, mass = (
            _cup_walls(0.07, 0.24, 0.007, 0.01, 16) + _handle(0.07, 0.24, 0.014),
            (0.2, 0.5, 0.9, 1),
            0.5,
        )
    else:
        raise ValueError(f"unknown held-out object {name!r}; choose from {', '.join(HELD_OUT)}")
    return ObjectSpec(name, name, parts, rgba, mass)
