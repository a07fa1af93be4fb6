import numpy as np
import pytest

from toolkit.world import panda
from toolkit.world import scene as W
from toolkit.world.panda import PANDA_HOME
from toolkit.world.scene import PANDA_OBSERVE
from toolkit.world.tasks import GOALS, reachable_goals


def test_fk_matches_placo():
    robot = panda.placo_robot()
    w = W.build_world(W.SceneSpec([], np.zeros((0, 4))))
    lim = panda.joint_limits()
    rng = np.random.default_rng(0)
    sid = w.model.site("panda/hand").id
    for _ in range(20):
        q = rng.uniform(lim[:, 0], lim[:, 1])
        for n, v in zip(panda.ARM_JOINTS, q):
            robot.set_joint(n, v)
        robot.update_kinematics()
        T = robot.get_T_world_frame("panda_hand")
        W.set_robot(w, q)
        assert np.linalg.norm(T[:3, 3] - w.data.site_xpos[sid]) < 1e-3
        assert np.abs(T[:3, :3] - w.data.site_xmat[sid].reshape(3, 3)).max() < 1e-3


def test_building_the_panda_leaves_no_temporary_files(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where MuJoCo's compiled XML is written
    panda.panda_mjcf_xml.cache_clear()
    xml = panda.panda_mjcf_xml()
    assert 'name="panda_link7"' in xml and 'name="tcp"' in xml
    assert list(tmp_path.iterdir()) == []


def test_home_pose_within_limits_and_tracked():

    lim = panda.joint_limits()
    for q in (PANDA_HOME, PANDA_OBSERVE):
        assert np.all(np.array(q) > lim[:, 0]) and np.all(np.array(q) < lim[:, 1])
    w = W.build_world(W.SceneSpec([], np.zeros((0, 4))))
    W.set_robot(w, PANDA_HOME)
    target = np.array(PANDA_HOME) + 0.2
    w.data.ctrl[:7] = target
    W.step(w, 1000)
    assert np.abs(w.data.qpos[w.arm_qpos] - target).max() < 0.02


def test_settled_scene_stays_put():
    w = W.random_world(11)
    before = np.array([w.object_pose(k)[0] for k in range(1, w.n_objects + 1)])
    W.step(w, 500)
    after = np.array([w.object_pose(k)[0] for k in range(1, w.n_objects + 1)])
    assert np.linalg.norm(after - before, axis=1).max() < 0.005


def test_same_seed_same_scene():
    a, b = W.random_world(21), W.random_world(21)
    assert [o.family for o in a.spec.objects] == [o.family for o in b.spec.objects]
    assert np.array_equal(a.data.qpos, b.data.qpos)
    c = W.random_world(22)
    assert not (a.data.qpos.shape == c.data.qpos.shape and np.allclose(a.data.qpos, c.data.qpos))


def test_kitchen_parts_and_drawer():
    w = W.random_world(3, drawer_open=True, big_box=True)
    from toolkit.world.kitchen import STATIC_PARTS

    parts = {STATIC_PARTS[p] for p in w.geom_part if p >= 0}
    assert {"counter", "cabinet", "drawer", "big_box"} <= parts
    assert np.all(w.geom_label[w.geom_part >= 0] == 0)


def test_unknown_family_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown object family"):
        W.sample_spec(np.random.default_rng(0), families=("teapot",))


def test_reachable_goals_leave_out_spots_off_the_counter_or_out_of_reach():
    assert reachable_goals(np.array([0.45, 0.0, 0.05])) == GOALS  # mid-counter: all four
    back = reachable_goals(np.array([0.70, 0.0, 0.05]))  # at the back of the counter
    assert "behind" not in back and "in_front_of" in back
    edge = reachable_goals(np.array([0.45, 0.52, 0.05]))  # at the counter's left edge
    assert "left_of" not in edge and "right_of" in edge


def test_pose_exists_looks_on_the_open_drawers_floor_too(monkeypatch):
    """Task 15's anchor stands in the open drawer: the pose that meets its goal ("right of") lies
    there, on the drawer's floor, and every drawer candidate's footprint lies inside the part of the
    drawer out from under the counter. Task 21 asks for "behind" an object in the drawer: behind it
    the drawer runs under the counter, where the camera sees nothing, so no pose counts. Task 57's
    query fits behind its anchor in the drawer only turned: at its own yaw alone, no pose counts."""
    from toolkit.world import goal_tasks, kitchen
    from toolkit.world.goal_tasks import _support_shifts, pose_exists
    from toolkit.world.tasks import make_task

    (x0, x1), (y0, y1), (floor, rim) = kitchen.drawer_box(True)
    for seed, exists in ((57, True), (21, False), (15, True)):
        task = make_task(seed, layout="dense")
        w = task.world
        assert w.spec.drawer_open and w.object_vertices(task.anchor)[:, 2].min() < rim
        before = w.data.qpos.copy()
        assert pose_exists(w, task.query, [(task.goal, task.anchor)]) == exists
        assert np.array_equal(w.data.qpos, before)  # the world is restored
        if seed == 57:
            monkeypatch.setattr(goal_tasks, "EXIST_YAWS", 1)
            assert not pose_exists(w, task.query, [(task.goal, task.anchor)])
            monkeypatch.undo()
    v = w.object_vertices(task.query)
    moved = v[None] + _support_shifts(w, v)[:, None]
    in_drawer = moved[:, :, 2].min(1) < rim
    assert in_drawer.any() and (~in_drawer).any()
    lo, hi = moved[in_drawer].min(1), moved[in_drawer].max(1)
    assert np.allclose(lo[:, 2], floor + 0.001)
    assert (lo[:, 0] >= x0 - 1e-9).all() and (hi[:, 0] <= kitchen.seen_drawer_box()[0][1] + 1e-9).all()
    assert (lo[:, 1] >= y0 - 1e-9).all() and (hi[:, 1] <= y1 + 1e-9).all()


def test_a_task_that_names_its_query_has_it_seen_and_standing_free():
    """Table 3's tasks: in the dense clutter the named object may first be a support (trials 70300,
    70502: another object stands on it) or hidden (70002); the task redraws the layout until it is
    seen and stands free."""
    from toolkit.world import predicates as P
    from toolkit.world import seeds
    from toolkit.world.tasks import make_task

    for seed, name in ((70300, "juice_carton"), (70502, "parmesan_can"), (70002, "sauce_bottle")):
        task = make_task(seed, query_name=name, reachable=True, layout="dense")
        assert task.world.spec.seed != seeds.task_world(
            seed
        )  # redrawn: the first layout had it under another or hidden
        assert (task.world.spec.seed - seeds.task_world(seed)) % seeds.TASK_REDRAW == 0
        assert task.names[task.query - 1] == name
        pairs = P.visible_pairs(task.obs.labels, task.world.n_objects)
        above = [p for p, row in zip(pairs, P.ground_truth(task.world, pairs)) if row[P.INDEX["above"]]]
        assert task.query in {i for p in pairs for i in p}
        assert all(task.query not in p for p in above), above


def test_no_two_seed_spaces_share_a_seed():
    """world/seeds.py at the sizes the README's figures use (evaluation seeds 0-3, 100 tasks each,
    Table 3's trial sets 0-3, the README's datasets, lessons' seeds 0-9): no task seed and no world
    seed is used by two spaces, and no dataset scene is built from a task's world seed."""
    from toolkit.models.classifier import HELD_OUT_TASKS
    from toolkit.world import seeds
    from toolkit.world.objects import HELD_OUT
    from toolkit.world.tasks import QUERY_DRAWS

    n = 100
    tasks = {
        "evaluation tasks": {seeds.eval_task(e, k) for e in range(4) for k in range(n)},
        "Figure 4's tasks": {seeds.eval_task(e, k, seeds.FIG4_TASKS) for e in range(4) for k in range(n)},
        "Table 3's trials": {
            seeds.table3_trial(e, i, t, box)
            for e in range(4)
            for i in range(len(HELD_OUT))
            for t in range(3)
            for box in (False, True)
        },
        "the classifier's tasks": {seeds.CLASSIFIER_TASKS + k for k in range(HELD_OUT_TASKS)},
        "benchmark tasks": {seeds.BENCH_TASKS + k for k in range(20)},
        "lessons' tasks": {
            b + 100 * e + k
            for b in (seeds.LESSON09_TASKS, seeds.LESSON11_TASKS, seeds.LESSON12_TASKS)
            for e in range(10)
            for k in range(50)
        },
    }
    worlds = {
        name: {seeds.task_world(s, r) for s in space for r in range(QUERY_DRAWS)} for name, space in tasks.items()
    }
    # goal_tasks: task seed s tries scene seeds 20 s + t (t < 20), its sequences 20 s + t + 7
    worlds["goal tasks"] = {
        seeds.goal_world(20 * s + t + d) for s in tasks["evaluation tasks"] for t in range(20) for d in (0, 7)
    }
    worlds["lesson 05's scenes"] = set(range(seeds.LESSON05_WORLDS, seeds.LESSON05_WORLDS + 500))
    for seed, size in ((seeds.DATA_TRAIN, 5000), (seeds.DATA_TEST, 200), (seeds.DATA_VAL, 200)):  # dataset.generate's
        worlds[f"dataset seed {seed}"] = {seeds.dataset_world(seed, i) for i in range(size)}
    for spaces in (tasks, worlds):
        names = list(spaces)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                assert not spaces[a] & spaces[b], f"{a} and {b} share seeds {sorted(spaces[a] & spaces[b])[:5]}"
