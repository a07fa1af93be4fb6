"""The YCB objects: every object of the set loads from the shipped parts file, its parts are convex,
few and cover the scan, the mug stays open, each settles on the counter without moving more than
5 mm; an unknown name and stale parts are refused with what to do."""

import numpy as np
import pytest

from toolkit import config as C
from toolkit.world import ycb
from toolkit.world.scene import SceneSpec, build_world, settle

NAMES = list(ycb.YCB)


def _outside(hull, points) -> np.ndarray:
    """How far each point lies outside a convex hull (0 inside): the largest signed plane distance."""
    d = points @ hull.face_normals.T - np.sum(hull.face_normals * hull.triangles[:, 0], axis=1)
    return np.maximum(d.max(axis=1), 0.0)


def test_the_set_is_a_kitchens_worth():
    assert len(NAMES) >= 20
    assert {"can", "box", "bottle", "mug", "bowl", "fruit"} <= {c for c, _, _ in ycb.YCB.values()}


@pytest.mark.parametrize("name", NAMES)
def test_each_object_loads_with_few_convex_parts_that_cover_its_scan(name):
    spec = ycb.ycb_object(name)
    assert spec.family == ycb.YCB[name][0] and spec.mass == ycb.YCB[name][2]
    assert 1 <= len(spec.parts) <= ycb.coacd_settings(name)["max_convex_hull"]
    assert all(p.is_convex and len(p.vertices) <= ycb.MAX_PART_VERTICES for p in spec.parts)
    scan = ycb.scan(name)
    lo, hi = scan.bounds
    assert np.allclose([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]], 0, atol=1e-6)  # base-centred
    points = scan.sample(1500, seed=0)
    gap = np.min([_outside(p, points) for p in spec.parts], axis=0)
    assert np.mean(gap < 0.005) > 0.95, (name, np.percentile(gap, [50, 95, 99]))


def test_the_mug_stays_open_for_a_finger():
    spec, scan = ycb.ycb_object("025_mug"), ycb.scan("025_mug")
    top = scan.vertices[scan.vertices[:, 2] > 0.97 * scan.bounds[1, 2]]
    inside = np.r_[top[:, :2].mean(0), 0.6 * scan.bounds[1, 2]]  # on the cup's axis, below its rim
    assert min(float(_outside(p, inside[None])[0]) for p in spec.parts) > 0.005


def test_the_bowl_s_parts_keep_within_its_thin_wall():
    """Where a rim grasp's inner finger closes (2 cm below the top), a ring 5 mm inside the bowl's wall
    is free of its parts all round but for a few spots (the parts follow the curve, not its chords)."""
    spec, scan = ycb.ycb_object("024_bowl"), ycb.scan("024_bowl")
    v = scan.vertices
    z = v[:, 2].max() - 0.02
    r_in = np.linalg.norm(v[np.abs(v[:, 2] - z) < 0.003, :2], axis=1).min()  # the wall's inner face there
    a = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    ring = np.c_[(r_in - 0.005) * np.cos(a), (r_in - 0.005) * np.sin(a), np.full(64, z)]
    gap = np.min([_outside(p, ring) for p in spec.parts], axis=0)
    assert np.mean(gap > 0.001) > 0.85, np.mean(gap > 0.001)


@pytest.mark.parametrize("group", range(3))
def test_each_object_settles_on_the_counter_within_5_mm(group):
    names = NAMES[group::3]
    xs, ys = np.linspace(0.35, 0.75, 3), np.linspace(-0.45, 0.45, 3)
    spots = [(x, y) for x in xs for y in ys][: len(names)]
    poses = np.array([[x, y, C.COUNTER_TOP_Z + 0.002, 0.0] for x, y in spots])
    world = build_world(SceneSpec([ycb.ycb_object(n) for n in names], poses))
    settle(world)
    for k, name in enumerate(names, start=1):
        at = world.object_pose(k)[0]
        assert np.linalg.norm(at - poses[k - 1, :3]) < 0.005, (name, at, poses[k - 1])


def test_an_unknown_name_and_stale_parts_say_what_to_do(tmp_path):
    with pytest.raises(ValueError, match="unknown YCB object 'teapot'; the set: 002_master_chef_can"):
        ycb.ycb_object("teapot")
    stale = tmp_path / "parts.npz"
    np.savez(stale, **{"025_mug/hash": np.array("0" * 16), "025_mug/part0": np.zeros((4, 3), np.float32)})
    with pytest.raises(ValueError, match="toolkit decompose"):
        ycb.ycb_object("025_mug", str(stale))
    with pytest.raises(FileNotFoundError, match="toolkit decompose"):
        ycb.ycb_object("025_mug", str(tmp_path / "none.npz"))


def test_decompose_makes_an_objects_parts_once(tmp_path):
    import os

    path = str(tmp_path / "parts.npz")
    ycb.make_parts(["009_gelatin_box"], path)
    parts = ycb.load_parts("009_gelatin_box", path)
    assert parts and all(p.is_convex for p in parts)
    written = os.stat(path).st_mtime_ns
    ycb.make_parts(["009_gelatin_box"], path)  # the scan has not changed: nothing is made or written again
    assert os.stat(path).st_mtime_ns == written
    assert [len(p.vertices) for p in ycb.load_parts("009_gelatin_box", path)] == [len(p.vertices) for p in parts]


def test_a_ycb_task_is_sensed_with_a_query_the_hand_can_take():
    """A kitchen of YCB scans, sensed (every object seen in the cloud), its query one the hand can
    take.  (The demo plans, grasps and places on it: test_cli's first demo, YCB by default.)"""
    from toolkit.world.tasks import make_task

    task = make_task(0, reachable=True, object_set="ycb")
    names = [str(n) for n in task.names]
    assert set(names) <= set(ycb.YCB) and ycb.fits_hand(names[task.query - 1])
    assert set(np.unique(task.obs.labels)) - {0} == set(range(1, len(names) + 1))


def test_the_procedural_set_stays_the_default_and_a_bad_set_is_refused():
    from toolkit.world.object_sets import task_objects
    from toolkit.world.objects import HELD_OUT

    assert task_objects() == HELD_OUT
    with pytest.raises(ValueError, match="unknown object set 'lego'; choose from procedural, ycb"):
        task_objects("lego")


def test_table3_runs_on_the_ycb_scans_the_hand_can_take(tmp_path, capsys):
    import json

    from toolkit.cli import main
    from toolkit.eval.table3 import queries

    assert set(queries("ycb")) == {n for n in ycb.YCB if ycb.fits_hand(n)}
    assert main(["eval", "table3", "--objects", "ycb", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    tried = {r["object"] for runs in out["runs"].values() for r in runs}
    assert tried and tried <= set(queries("ycb"))


def test_goal_and_sequence_tasks_on_ycb_move_only_what_the_hand_can_take():
    from toolkit.world.goal_tasks import make_goal_task, make_sequence_task

    goal = make_goal_task(0, object_set="ycb")
    names = [o.name for o in goal.world.spec.objects]
    assert set(names) <= set(ycb.YCB) and ycb.fits_hand(names[goal.query - 1])
    seq = make_sequence_task(0, 2, object_set="ycb")
    assert all(ycb.fits_hand(seq.world.spec.objects[q - 1].name) for q, _ in seq.steps)


def test_ycb_scenes_generate_for_testing_and_never_for_training(tmp_path, capsys):
    from toolkit.cli import main
    from toolkit.world import dataset

    data = str(tmp_path / "ycb")
    assert main(["generate", "--scenes", "2", "--out", data, "--objects", "ycb"]) == 0
    assert dataset.read_meta(data)["objects"] == "ycb"
    cats = {c for c, _, _ in ycb.YCB.values()}
    assert all(set(map(str, s["families"])) <= cats for s in dataset.load(data))
    capsys.readouterr()
    assert main(["train", "relation", "--data", data, "--out", str(tmp_path / "m")]) == 2
    assert "holds YCB scenes: the models train on the procedural families only" in capsys.readouterr().err
    assert main(["eval", "table2", "--data", data, "--out", str(tmp_path)]) == 2
    assert f"{data!r} holds ycb scenes, not procedural" in capsys.readouterr().err


def test_the_classifier_is_graded_on_ycb_categories_it_was_trained_on_and_names_the_rest(tmp_path, capsys):
    import json

    from toolkit.cli import main
    from toolkit.models.classifier import CATEGORIES, true_category

    assert true_category("019_pitcher_base") == "mug" and true_category("large_pitcher") == "mug"
    assert main(["eval", "classifier", "--objects", "ycb", "--scenes", "3", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["graded"] == sum(out["by_category"]["count"].values()) <= out["clouds"]
    assert set(out["by_category"]["count"]) <= set(CATEGORIES)
    assert all(true_category(n) == "fruit" for n in out["ungraded_named_as"])
    named = [c for counts in out["ungraded_named_as"].values() for c in counts]
    assert set(named) <= set(CATEGORIES)
