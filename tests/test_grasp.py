"""Grasp candidates on object clouds (robot/grasp.py, robot/rims.py)."""

import numpy as np
import pytest

from toolkit.robot import hand as H
from toolkit.robot.settings import MOTION


def test_top_grasps_on_a_bottle_hold_the_neck_not_the_shoulder():
    """The pads may not close on the widening shoulder: every top grasp on a bottle, seen from
    above like the camera sees it, has its fingertips within the neck."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    bottle = objects.make_held_out("sauce_bottle").mesh
    pts, faces = bottle.sample(6000, return_index=True)
    seen = pts[bottle.face_normals[faces][:, 2] > -0.2] + np.array([0.5, 0.0, 0.0])  # faces a top camera sees
    top_grasps = [g for g in G.candidates(seen, 0.0) if g.kind == "top"]
    assert top_grasps
    neck_bottom = 0.82 * bottle.bounds[1, 2]  # objects._bottle: the neck starts at 82% of the height
    for g in top_grasps:
        assert g.X_WG[2, 3] + H.FINGER_PAD[1] > neck_bottom - 0.002 and g.width < 0.04
        assert np.allclose(g.X_WG[:2, 3], [0.5, 0.0], atol=0.004)  # centred on the top face, not the cloud's mean


@pytest.mark.parametrize("yaw", [0.0, 2.0])
def test_rim_grasps_sit_on_the_mugs_rim_and_one_grasp_takes_its_handle(yaw):
    """A red mug seen from above, turned: the rim grasps, upright and leaning, lie on its rim (within
    3 mm of the wall's middle, though the handle pulls the top face's middle 1 cm off the axis), none
    where the handle sticks out, and one grasp closes across the handle, halfway out along it."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    mug = objects.make_held_out("red_mug").mesh
    pts, faces = mug.sample(20000, return_index=True, seed=0)
    seen = pts[mug.face_normals[faces][:, 2] > -0.2]  # faces a top camera sees
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    at = np.array([0.5, 0.1, 0.0])
    grasps = G.candidates(seen @ R.T + at, 0.0)
    handle_dir = R[:2, 0]  # objects._handle: the handle is on the mesh's +x side
    rim = [g for g in grasps if g.kind in ("rim", "tilted_rim")]
    assert sum(g.kind == "rim" for g in rim) >= 4
    leans = {round(np.degrees(np.arccos(-g.X_WG[2, 2]))) for g in rim}
    assert {0, 20} <= leans <= {0, 20, 35}  # upright, and leaning as tilted top grasps do (MotionSettings.tilts)
    for g in rim:
        out = g.X_WG[:2, 3] - at[:2]
        assert abs(np.linalg.norm(out) - (0.04 - 0.003)) < 0.003  # objects: radius 4 cm, wall 6 mm
        side = abs(handle_dir[0] * out[1] - handle_dir[1] * out[0])
        assert out @ handle_dir < 0 or side > 0.009 + 0.011  # the outer finger clears the 18 mm handle
    (h,) = [g for g in grasps if g.kind == "handle"]
    out = h.X_WG[:2, 3] - at[:2]
    assert 0.045 < out @ handle_dir < 0.065 and abs(handle_dir[0] * out[1] - handle_dir[1] * out[0]) < 0.004
    assert abs(h.X_WG[:2, 1] @ handle_dir) < 0.05 and h.width < 0.03  # closing across the handle


@pytest.mark.parametrize("deg", [7, 20, 37])
def test_top_grasps_close_square_to_a_turned_cartons_faces(deg):
    """A 7 cm carton spans 7.9 cm across the fingers when turned 7.5 degrees from them, past the
    opening's limit; the top face's tightest rectangle gives the faces' directions, so a turned carton
    still gets top grasps, each closing within 2 degrees of a face's normal. (The fit is tight: 7 cm
    in a 7.2 cm limit. With unseeded samples, 1 cloud in 30 at 37 degrees got none; seeded here.)"""
    import trimesh

    from toolkit.robot import grasp as G
    from toolkit.world import objects

    carton = objects.make_held_out("juice_carton").mesh
    pts, faces = trimesh.sample.sample_surface(carton, 6000, seed=0)
    seen = pts[carton.face_normals[faces][:, 2] > -0.2]  # the faces a camera above sees
    th = np.deg2rad(deg)
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    tops = [g for g in G.candidates(seen @ R.T + np.array([0.5, 0.1, 0.0]), 0.0) if g.kind == "top"]
    assert tops
    for g in tops:
        off = (np.rad2deg(np.arctan2(g.X_WG[1, 1], g.X_WG[0, 1])) - deg) % 90
        assert min(off, 90 - off) < 2.0 and g.width < H.MAX_OPENING - 2 * MOTION.min_margin


def _seen_from_above(mesh, deg, at, n=6000):
    """Points on the faces of `mesh` a camera above sees, turned by `deg` about z and moved to `at`."""
    import trimesh

    pts, faces = trimesh.sample.sample_surface(mesh, n, seed=0)
    seen = pts[mesh.face_normals[faces][:, 2] > -0.2]
    th = np.deg2rad(deg)
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    return seen @ R.T + np.asarray(at, float)


def test_top_grasps_on_a_long_box_never_close_across_its_faces_at_a_slant():
    """A 12 x 4.5 cm macaroni box turned 30 degrees: a closing line at a slant spans less than the
    opening but would meet the box's edges, so every top, tilted and side grasp closes within
    10 degrees of square to a face; a round can keeps the 12 fixed closing angles."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 30, (0.5, 0.1, 0.0))
    kept = [g for g in G.candidates(box, 0.0) if g.kind in ("top", "tilted", "side")]
    assert kept
    for g in kept:
        off = (np.rad2deg(np.arctan2(g.X_WG[1, 1], g.X_WG[0, 1])) - 30) % 90
        assert min(off, 90 - off) <= 10.0 + 1e-6
    can = _seen_from_above(objects.make_held_out("parmesan_can").mesh, 30, (0.5, 0.1, 0.0))
    angles = {
        round(np.rad2deg(np.arctan2(g.X_WG[1, 1], g.X_WG[0, 1])) % 180)
        for g in G.candidates(can, 0.0)
        if g.kind == "top"
    }
    assert len(angles) >= 12


def test_a_box_beside_a_taller_neighbour_is_taken_off_centre_away_from_it():
    """A 16 x 6 cm cookie box with a taller box standing 11 cm from its centre, along the line the
    fingers close on: the hand (21 cm along that line) meets the neighbour at every centred top
    grasp, and a top grasp shifted along the face away from the neighbour clears it."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    box = _seen_from_above(objects.make_held_out("cookie_box").mesh, 0, (0.5, 0.0, 0.0))  # long side along x
    tall = objects._box(0.08, 0.06, 0.26)
    neighbour = _seen_from_above(tall, 0, (0.55, 0.11, 0.0))  # beyond the box's +y face, toward its +x end
    clear = [g for g in G.candidates(box, 0.0) if H.count_collisions(g.X_WG, g.width, neighbour) <= 3]
    centred = [g for g in G.candidates(box, 0.0) if g.kind == "top"]
    assert centred and all(H.count_collisions(g.X_WG, g.width, neighbour) > 3 for g in centred)
    shifted = [g for g in clear if g.kind == "shifted"]
    assert shifted and all(g.X_WG[0, 3] < 0.5 - 0.015 for g in shifted)  # off the centre, away from the neighbour


def test_side_grasps_stop_the_hand_short_of_the_objects_near_side():
    """A 12 x 4.5 cm macaroni box seen from above, long side toward the robot: a side grasp centred
    on it would put the hand's face 2 cm into its near end, so side grasps along its length are
    backed off along their approach until the face is side_gap short of it; a 22 cm box would need
    more than side_back and gets no side grasp along its length."""
    from toolkit.robot import grasp as G
    from toolkit.world import objects

    def side_along(cloud):
        return [g for g in G.candidates(cloud, 0.0) if g.kind == "side" and abs(g.X_WG[0, 2]) > 0.95]

    box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 0, (0.5, 0.0, 0.0))
    if np.ptp(box[:, 0]) < np.ptp(box[:, 1]):  # the long side along x, toward the robot
        box = _seen_from_above(objects.make_held_out("macaroni_box").mesh, 90, (0.5, 0.0, 0.0))
    near = box[:, 0].min()
    along = side_along(box)
    assert along
    for g in along:
        face = g.X_WG[:3, 3] + H.HAND_BOX[1][2] * g.X_WG[:3, 2]  # the hand's face, on its axis
        assert abs((near - face[0]) - MOTION.side_gap) < 0.004
        assert H.hand_on_object(g.X_WG, box) <= 3
    long_box = _seen_from_above(objects._box(0.22, 0.05, 0.1), 0, (0.5, 0.0, 0.0))
    assert not side_along(long_box)


def test_a_mug_whose_handle_pulls_its_top_face_off_the_axis_is_grasped_on_its_rim():
    """Sequence task (9, 2)'s red mug: its handle moves the top face's middle off the mug's axis, so
    the axis is found from the circle through the rim's points; the rim grasps lie on the rim."""
    from toolkit.robot.grasp import candidates
    from toolkit.world.goal_tasks import make_sequence_task

    task = make_sequence_task(9, 2)
    k = next(k for k in range(1, task.world.n_objects + 1) if task.world.spec.objects[k - 1].name == "red_mug")
    axis = task.world.object_pose(k)[0][:2]
    v = task.world.object_vertices(k)
    radius = np.median(np.linalg.norm(v[v[:, 2] > v[:, 2].max() - 0.005, :2] - axis, axis=1))
    rim = [g for g in candidates(task.obs.object_cloud(k)) if g.kind in ("rim", "tilted_rim")]
    off = [np.linalg.norm(g.X_WG[:2, 3] - axis) - radius for g in rim]
    assert len(off) >= 3 and all(abs(d) < 0.005 for d in off), off


def test_the_grasps_follow_the_motion_settings_they_are_given():
    """MotionSettings passed in, not module constants patched: without tilts no grasp leans, with the
    side approaches kept within 20 degrees none comes from further round, and the defaults hold both."""
    import dataclasses

    from toolkit.robot import grasp as G
    from toolkit.robot.settings import MOTION
    from toolkit.world import objects

    can = _seen_from_above(objects.make_held_out("parmesan_can").mesh, 0, (0.5, 0.1, 0.0))
    kinds = lambda s: {g.kind for g in G.candidates(can, 0.0, s)}  # noqa: E731
    assert "tilted" in kinds(MOTION) and "tilted" not in kinds(dataclasses.replace(MOTION, tilts=()))
    narrow = dataclasses.replace(MOTION, side_angles=(-20, 0, 20))
    radial = np.arctan2(0.1, 0.5)
    for g in G.candidates(can, 0.0, narrow):
        if g.kind == "side":
            off = np.degrees(np.arctan2(g.X_WG[1, 2], g.X_WG[0, 2]) - radial)
            assert abs((off + 180) % 360 - 180) <= 20.5  # about the top face's centre, within a degree of (0.5, 0.1)


def test_a_round_fruit_is_squeezed_at_its_widest_and_a_tall_box_from_its_top():
    """The best grasp of a lemon scan seen from above closes its pads at its middle height (its
    widest: above it the squeeze would push it down out of the fingers); a sugar box, too tall for
    top grasps to reach its middle, keeps its top grasp first."""
    from toolkit.robot import grasp as G
    from toolkit.world import ycb

    for name, kind in (("014_lemon", "top"), ("004_sugar_box", "top")):
        scan = ycb.scan(name)
        pts, faces = scan.sample(6000, return_index=True, seed=0)
        seen = pts[scan.face_normals[faces][:, 2] > -0.2] + np.array([0.5, 0.0, 0.0])
        best = max(G.candidates(seen, 0.0), key=lambda g: g.score)
        assert best.kind == kind, name
        if name == "014_lemon":
            assert abs(best.X_WG[2, 3] - scan.bounds[1, 2] / 2) < 0.005  # at its middle height
        else:
            assert best.X_WG[2, 3] > scan.bounds[1, 2] - 0.05  # near its top


def test_a_fruits_contacts_resist_rolling_and_a_cans_do_not():
    """A fruit's geoms compile with rolling friction (condim 6, ycb.FRUIT_ROLLING: its soft skin's
    flattened contact); a can of rigid packaging keeps condim 4, without it."""
    import mujoco

    from toolkit import config as C
    from toolkit.world import scene as W
    from toolkit.world import ycb

    poses = np.array([[0.5, -0.1, C.COUNTER_TOP_Z + 0.002, 0.0], [0.5, 0.1, C.COUNTER_TOP_Z + 0.002, 0.0]])
    world = W.build_world(W.SceneSpec([ycb.ycb_object("014_lemon"), ycb.ycb_object("005_tomato_soup_can")], poses))
    m = world.model
    for k, (condim, rolling) in enumerate(((6, ycb.FRUIT_ROLLING), (4, 0.0001)), start=1):
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == world.body_ids[k - 1]]
        assert geoms and all(m.geom_condim[g] == condim for g in geoms)
        assert all(m.geom_friction[g][2] == pytest.approx(rolling) for g in geoms)
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"obj{k}") == world.body_ids[k - 1]


def test_a_bananas_arc_is_no_rim_and_its_top_grasps_sit_on_it():
    """Seen from above, a banana's top band is an arc with nothing near the circle it bends along: it
    is hollow there, but its points do not go around, so it is not an open container."""
    from toolkit.robot.rims import rim_grasps
    from toolkit.robot.settings import MOTION

    rng = np.random.default_rng(0)
    a = rng.uniform(-1.2, 1.2, 1500)  # 140 degrees of a 9 cm circle, 3.5 cm thick, 3.5 cm high
    r = 0.09 + rng.uniform(-0.0175, 0.0175, 1500)
    banana = np.c_[0.5 + r * np.cos(a), r * np.sin(a), rng.uniform(0.0, 0.035, 1500)]
    top = np.percentile(banana[:, 2], 98)
    assert rim_grasps(banana, top, MOTION) == ([], 0.0)
    from toolkit.robot.grasp import candidates

    grasps = candidates(banana)
    assert grasps and not any(g.kind in ("rim", "tilted_rim", "handle") for g in grasps)
    near = np.linalg.norm(banana[:, None, :2] - np.array([g.X_WG[:2, 3] for g in grasps])[None], axis=2).min(0)
    assert near.max() < 0.01  # every grasp closes on the banana, none at the empty middle of its bend


def test_the_fingers_open_wider_than_the_seen_width_where_the_scene_leaves_room():
    """A top grasp of a 4 cm wide view: with nothing near, the fingers straddle 1.2 cm more (a cup's
    rim seen from one side is wider than its cloud); a neighbour's points 5.55 cm out along the
    closing line (past a finger's outer side) leave room for 6 mm more; 5.25 cm out for none."""
    from toolkit.robot import grasp as G
    from toolkit.robot.hand import frame

    g = G.Grasp(frame(np.array([0, 0, -1.0]), np.array([0, 1.0, 0]), np.array([0.5, 0.0, 0.05])), 0.04, "top", 1.0)
    wall = lambda y: np.c_[np.full(20, 0.5), np.full(20, y), np.linspace(0.03, 0.07, 20)]  # noqa: E731
    far = np.array([[0.9, 0.5, 0.05]])
    assert G._widest_clear(g, MOTION.pregrasp, far, MOTION).width == pytest.approx(0.052)
    assert G._widest_clear(g, MOTION.pregrasp, wall(0.0555), MOTION).width == pytest.approx(0.046)
    assert G._widest_clear(g, MOTION.pregrasp, wall(0.0525), MOTION).width == pytest.approx(0.04)
    assert G._widest_clear(g, MOTION.pregrasp, wall(0.03), MOTION) is None  # the fingers would land on it


def test_a_marker_lying_flat_is_taken_from_the_top_with_the_fingertips_above_the_counter():
    """A 1.8 cm thick cylinder lying on the counter: no side grasp (its pads would pass over it);
    every top grasp keeps its fingertips tip_above_support over the support and its pads on the
    object's upper half."""
    import trimesh

    from toolkit.robot import grasp as G

    marker = trimesh.creation.cylinder(radius=0.009, height=0.12)
    marker.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    marker.apply_translation([0.55, 0.1, 0.009])
    pts, faces = marker.sample(4000, return_index=True, seed=0)
    seen = pts[marker.face_normals[faces][:, 2] > -0.2]
    grasps = G.candidates(seen, 0.0)
    assert grasps and not [g for g in grasps if g.kind == "side"]
    for g in [g for g in grasps if g.kind == "top"]:
        tip = g.X_WG[2, 3] - H.FINGER_TIP  # the fingertips, 1 cm past the TCP along the approach (down)
        assert tip >= MOTION.tip_above_support - 1e-6 and g.X_WG[2, 3] + H.FINGER_PAD[0] < 0.018
