"""The collision checks of the hand, the arm and the carried object (robot/clearance.py)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from toolkit.robot import ik as IKm
from toolkit.robot.settings import MOTION
from toolkit.world.panda import PANDA_HOME


@pytest.fixture(scope="module")
def ik():
    return IKm.IK()


def test_the_hand_must_clear_the_scene_above_a_placement():
    """hand_clear: a top grasp 8 cm from a tall box's face passes with the hand's long side (its
    closing direction) along the face, and fails with it pointing at the face (the hand is 21 cm long)."""
    from toolkit.robot.clearance import hand_clear
    from toolkit.robot.hand import frame as _frame

    g = np.random.default_rng(0)
    wall = np.c_[g.uniform(0.58, 0.62, 3000), g.uniform(-0.1, 0.1, 3000), g.uniform(0.0, 0.3, 3000)]
    counter = np.c_[g.uniform(0.3, 0.7, 3000), g.uniform(-0.3, 0.3, 3000), np.zeros(3000)]
    scene = np.concatenate([wall, counter])
    down = np.array([0, 0, -1.0])
    along = _frame(down, np.array([0, 1.0, 0]), np.array([0.5, 0.0, 0.05]))  # closing along the face
    toward = _frame(down, np.array([1.0, 0, 0]), np.array([0.5, 0.0, 0.05]))  # closing toward the face
    assert hand_clear(along, 0.04, scene)
    assert not hand_clear(toward, 0.04, scene)
    far = toward.copy()
    far[0, 3] = 0.4  # 18 cm from the face: clear
    assert hand_clear(far, 0.04, scene)


def test_arm_check_counts_scene_points_inside_the_forearm():
    """ArmChecker: points at link5's centre are inside it; the same points moved 40 cm above the arm
    are not; and a different configuration moves the link away from them."""
    from helpers import two_box_world

    from toolkit.robot.clearance import ArmChecker

    w = two_box_world((0.5, 0.1, 0.0), (0.55, -0.15, 0.0))
    arm = ArmChecker(w)
    home = np.array(PANDA_HOME)
    arm.hits(home, np.zeros((1, 3)))
    g5 = next(g for g, *_ in arm.hulls if w.model.body(w.model.geom_bodyid[g]).name == "panda/panda_link5")
    centre = arm.data.geom_xpos[g5].copy()
    blob = centre + np.random.default_rng(0).uniform(-0.01, 0.01, (20, 3))
    assert arm.hits(home, blob) == 20
    assert arm.hits(home, blob + [0, 0, 0.4]) == 0
    turned = home.copy()
    turned[0] += 1.0  # the base joint swings the arm ~57 degrees
    assert arm.hits(turned, blob) == 0
    assert not arm.clear([home, turned], blob) and arm.clear([turned], blob)


def test_the_hand_on_its_way_in_must_clear_the_object_itself(ik):
    """clearance.hand_clear_along: the gripper's boxes at every configuration of a path. A move of the
    hand pointing down whose middle passes through a can's cloud is refused; the same move with the
    can 30 cm aside is clear."""
    from toolkit.robot.clearance import hand_clear_along

    T0, T1 = np.eye(4), np.eye(4)
    T0[:3, :3] = T1[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down
    T0[:3, 3], T1[:3, 3] = (0.45, -0.2, 0.25), (0.45, 0.2, 0.25)
    qs = [ik.solve_any(T0, np.array(PANDA_HOME)).q]
    qs.append(ik.solve(T1, qs[0]).q)
    path = np.linspace(qs[0], qs[1], 20)
    mid = ik.fk(path[10])[:3, 3]
    g = np.random.default_rng(0)
    th = g.uniform(0, 2 * np.pi, 800)
    can = np.c_[0.03 * np.cos(th), 0.03 * np.sin(th), g.uniform(0.04, 0.12, 800)] + mid  # where the hand passes
    assert not hand_clear_along(ik, path, 0.06, cKDTree(can))
    assert hand_clear_along(ik, path, 0.06, cKDTree(can + (0.3, 0.0, 0.0)))


def test_carried_object_must_clear_the_scene(ik):
    """carried_clear: a 4 cm cube held at the TCP and carried 20 cm along x is blocked by points in
    its way, not by points 15 cm to its side."""
    from toolkit.robot.clearance import carried_clear
    from toolkit.robot.motion import straight_line

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    T1 = T0.copy()
    T1[0, 3] += 0.20
    line = straight_line(ik, q0, T0, T1)
    cube = T0[:3, 3] + np.random.default_rng(0).uniform(-0.02, 0.02, (300, 3))
    wall = T0[:3, 3] + np.array([0.10, 0.0, 0.0]) + np.random.default_rng(1).uniform(-0.01, 0.01, (50, 3))
    assert not carried_clear(ik, line, T0, cube, wall)
    assert carried_clear(ik, line, T0, cube, wall + np.array([0.0, 0.15, 0.0]))


def test_the_carried_object_must_clear_the_unseen_backs_of_things(ik):
    """with_unseen_back fills in a cloud's far side (+x, away from the camera) by HIDDEN_FAR. A 4 cm
    cube held still beside a wall seen only up to 8 mm short of it in x passes the bare check, not
    the one with the wall's back filled in (a carried object can catch a neighbour's unseen back)."""
    from toolkit.robot.clearance import carried_clear
    from toolkit.robot.placements import HIDDEN_FAR, with_unseen_back

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    cube = T0[:3, 3] + np.random.default_rng(0).uniform(-0.02, 0.02, (300, 3))
    wall = np.random.default_rng(1).uniform(-0.02, 0.02, (200, 3)) * [0.0, 1.0, 1.0]  # a face in the y-z plane
    wall += T0[:3, 3] + [-0.02 - MOTION.carry_margin - 0.008, 0.0, 0.0]  # its seen face 8 mm + margin short of the cube
    filled = with_unseen_back(wall)
    assert filled[:, 0].max() - wall[:, 0].max() == pytest.approx(HIDDEN_FAR, abs=1e-6)
    assert filled[:, 0].min() == pytest.approx(wall[:, 0].min(), abs=1e-6)
    assert carried_clear(ik, [q0], T0, cube, wall)
    assert not carried_clear(ik, [q0], T0, cube, filled)


def test_an_edge_cutting_into_the_carried_object_is_a_hit(ik):
    """carried_clear: the object's cloud is its surface. A 10 cm box seen as its faces (points 1 cm
    apart) is held still while an edge runs through its middle, 5 cm from every face point: the
    margin alone would pass it, the hull does not; the same edge 2 cm outside the box passes."""
    from toolkit.robot.clearance import carried_clear

    q0 = np.array(PANDA_HOME)
    T0 = ik.fk(q0)
    u = np.arange(-0.05, 0.0501, 0.01)
    a, b = (x.ravel() for x in np.meshgrid(u, u))
    h = np.full_like(a, 0.05)
    faces = np.concatenate(
        [np.c_[a, b, s * h] for s in (-1, 1)]
        + [np.c_[a, s * h, b] for s in (-1, 1)]
        + [np.c_[s * h, a, b] for s in (-1, 1)]
    )
    box = faces + T0[:3, 3]
    edge = T0[:3, 3] + np.c_[np.linspace(-0.02, 0.02, 9), np.zeros(9), np.zeros(9)]
    assert cKDTree(box).query(edge)[0].min() > MOTION.carry_margin
    assert not carried_clear(ik, [q0], T0, box, edge)
    assert carried_clear(ik, [q0], T0, box, edge + [0.0, 0.0, 0.07])


@pytest.mark.parametrize("shape", ["a marker lying flat", "a box"])
def test_the_hull_test_gives_the_triangulations_answer(shape):
    """clearance.inside_hull, which sets aside the points outside a face's plane before the
    triangulation's search, finds the points find_simplex finds, inside, outside and near the faces."""
    import trimesh
    from scipy.spatial import Delaunay

    from toolkit.robot.clearance import hull_planes, inside_hull

    rng = np.random.default_rng(0)
    if shape == "a box":
        mesh = trimesh.creation.box((0.06, 0.04, 0.12))
    else:
        mesh = trimesh.creation.cylinder(radius=0.009, height=0.12)
        mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    cloud = np.asarray(mesh.sample(400, seed=0)) + rng.normal(0, 0.001, (400, 3))
    tri = Delaunay(cloud)
    planes = hull_planes(tri, cloud.mean(0))
    points = np.r_[
        rng.uniform(cloud.min(0) - 0.02, cloud.max(0) + 0.02, (4000, 3)),  # around it
        cloud[:200] * 0.999 + cloud.mean(0) * 0.001,  # just inside the surface
        cloud[:200] * 1.001 - cloud.mean(0) * 0.001,  # just outside it
    ]
    found = inside_hull(tri, planes, points)
    assert np.array_equal(found, tri.find_simplex(points) >= 0)
    assert 100 < found.sum() < len(points) - 100
