"""The evaluation chapter: run logs, statistics, Table 1, Table 3 and the benchmarks' reference checks."""

import json
import os

import numpy as np
import pytest
from test_cli import in_process

from toolkit import config as C


def test_run_log_keeps_whole_rows_and_refuses_another_setup(tmp_path):
    from toolkit.eval.runlog import RunLog

    path = tmp_path / "t.log.jsonl"
    log = RunLog(str(path), {"what": "x", "seed": 0})
    log.add(3, {"ok": np.bool_(True), "moved": np.float64(0.25)})
    log.add(4, {"ok": False, "moved": None})
    log.add(6, ["padlock", True, np.bool_(False), "motion: no grasp", 0])  # a Table 3 row is a tuple
    with open(path, "a") as fh:  # a stop in the middle of writing a row
        fh.write('{"key": "5", "row": {"ok": tr')
    again = RunLog(str(path), {"what": "x", "seed": 0})
    assert again.resumed == 3 and 3 in again and 6 in again and 5 not in again
    assert again[3] == {"ok": True, "moved": 0.25}
    with pytest.raises(ValueError, match=r"another run: seed 0 \(now 1\); --fresh"):  # other settings: refused
        RunLog(str(path), {"what": "x", "seed": 1})
    fresh = RunLog(str(path), {"what": "x", "seed": 1}, resume=False)  # --fresh: the old log set aside
    assert fresh.resumed == 0 and (tmp_path / "t.log.jsonl.old").exists()


def _stopped_after_one_scene(whole, folder, what):
    """The run log of a run of `what` stopped after its first scene, written into `folder`: the
    whole run's settings line and its first scene's rows (their keys start with that scene's seed)."""
    lines = (whole / f"{what}.log.jsonl").read_text().splitlines()
    first = json.loads(lines[1])["key"].split("/")[0]
    kept = [lines[0]] + [x for x in lines[1:] if json.loads(x)["key"].split("/")[0] == first]
    folder.mkdir()
    (folder / f"{what}.log.jsonl").write_text("\n".join(kept) + "\n")
    return len(kept) - 1


def test_a_stopped_table1_resumes_to_the_table_a_whole_run_gives(tmp_path):
    """eval table1 stopped after one scene, run again for two, gives what one run for two gives."""
    from toolkit.cli import main

    base = ["eval", "table1", "--preset", "full_lf100,no_discriminator", "--json"]
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "b"), "--no-resume"]) == 0
    assert _stopped_after_one_scene(tmp_path / "b", tmp_path / "a", "table1") == 1 + 2  # exists, two presets
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "a")]) == 0
    a, b = (json.load(open(tmp_path / d / "table1.json")) for d in "ab")
    assert a["scenes"] == b["scenes"] == 2
    assert a["rows"] == b["rows"] and a["variants"] == b["variants"]
    assert a["plot"].endswith("table1.png") and os.path.getsize(a["plot"]) > 10_000  # the bar chart
    wp = a["with_pose"]  # the columns again on the tasks where a pose meets the goal by ground truth
    assert wp["exists"] == b["with_pose"]["exists"] and wp["tasks"] == sum(wp["exists"])
    for p, rows in a["rows"].items():
        kept = [r["successful"] for r, e in zip(rows, wp["exists"]) if e]
        got = wp["variants"][p]["successful"]
        assert got == pytest.approx(np.mean(kept)) if kept else np.isnan(got)
    drawer, counter = a["by_anchor"]["drawer"], a["by_anchor"]["counter"]  # where the anchors stand
    assert drawer["tasks"] + counter["tasks"] == 2 and drawer["with_pose"] + counter["with_pose"] == wp["tasks"]
    for p, rows in a["rows"].items():
        assert drawer["successful"][p] + counter["successful"][p] == sum(r["successful"] for r in rows)
    lines = (tmp_path / "a" / "table1.log.jsonl").read_text().splitlines()
    assert len(lines) == 1 + 2 * (1 + 2)  # settings, then per scene whether a pose exists and a row per preset


def test_table1_tells_an_anchor_in_the_open_drawer_from_one_on_the_counter():
    """Task 15's anchor stands in the open drawer (test_world), task 7's on the counter."""
    from toolkit.eval.table1 import anchor_in_drawer
    from toolkit.world.tasks import make_task

    assert anchor_in_drawer(make_task(15)) and not anchor_in_drawer(make_task(7))


def test_pearson_interval_covers_the_true_correlation_as_often_as_it_says():
    """Figure 4's 95% bootstrap interval of r: over many sets of 100 pairs drawn with a true
    correlation of -0.3, the interval holds -0.3 in about 95% of sets; one pose that moved far
    widens it."""
    from toolkit.eval.stats import pearson_interval

    rng, rho, n, hits, sets = np.random.default_rng(0), -0.3, 100, 0, 300
    for k in range(sets):
        x = rng.normal(size=n)
        y = rho * x + np.sqrt(1 - rho**2) * rng.normal(size=n)
        lo, hi = pearson_interval(x, y, draws=1000, seed=k)
        assert lo < np.corrcoef(x, y)[0, 1] < hi
        hits += lo <= rho <= hi
    assert 0.90 < hits / sets < 0.98
    x, y = rng.normal(size=n), rng.normal(size=n)
    lo, hi = pearson_interval(x, y)
    x[0], y[0] = 30.0, -30.0  # one outlier makes r led by one point
    lo2, hi2 = pearson_interval(x, y)
    assert hi2 - lo2 > 2 * (hi - lo)
    assert pearson_interval(x, y) == pearson_interval(x, y)  # the same seed, the same interval
    assert np.isnan(pearson_interval([1, 2, 3], [3, 1, 2])[0])


def test_table3_pools_its_trial_sets(tmp_path):
    """eval table3 --sets 2 (quick mode: 1 object x 1 trial per setting and set) reports each set
    and pools them: the pooled counts are the sets' sums, the rates are fractions of them."""

    r = in_process("eval", "table3", "--sets", "2", "--json", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr[-1500:]
    out = json.loads(r.stdout)
    assert out["seeds"] == [0, 1] and set(out["per_seed"]) == {"0", "1"}
    for setting in ("table", "table_with_box"):
        pooled, sets = out["settings"][setting], [out["per_seed"][s][setting] for s in ("0", "1")]
        for key in ("trials", "grasped", "placed"):
            assert pooled[key] == sum(s[key] for s in sets)
        assert pooled["trials"] == 2 and 0 <= pooled["plan"] <= 1 and 0 <= pooled["grasp"] <= 1
        assert pooled["grasp"] == pooled["grasped"] / pooled["trials"]
        if pooled["grasped"]:
            assert pooled["placement"] == pooled["placed"] / pooled["grasped"]
        runs = out["runs"][setting]
        assert len(runs) == 2 and sum(r["placed"] for r in runs) == pooled["placed"]
        assert {r["set"] for r in runs} == {0, 1} and all(isinstance(r["seed"], int) for r in runs)
        plans = [r["placement"]["plans"] for r in runs]
        assert all(0 <= n <= out["replans"] + 1 for n in plans) and out["replans"] == 2
        assert pooled["replanned"] == sum(n > 1 for n in plans) >= pooled["planned_on_replan"]


def test_bench_pointnet_fast_path_scores_as_the_naive_reference():
    """The benchmark's two formulations give the same scores on the planner's real inputs and on synthetic ones."""
    from toolkit.eval.bench_pointnet import bench_pointnet

    out = bench_pointnet(rounds=2)
    assert out["naive_gives_same_scores"] and out["synthetic"]["naive_gives_same_scores"]
    assert out["poses_per_s"] > 0 and out["naive_poses_per_s"] > 0


def test_a_stopped_goals_eval_resumes_and_counts_where_a_pose_exists(tmp_path):
    """eval goals stopped after one scene, run again for two, gives what one run for two gives."""
    from toolkit.cli import main

    base = ["eval", "goals", "--json"]
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "b"), "--no-resume"]) == 0
    assert _stopped_after_one_scene(tmp_path / "b", tmp_path / "a", "goals") == 2  # both planners
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "a")]) == 0
    a, b = (json.load(open(tmp_path / d / "goals.json")) for d in "ab")
    assert a["rows"] == b["rows"] and a["where_a_pose_exists"] == b["where_a_pose_exists"]
    assert a["scenes_with_a_pose"] == sum(r["exists"] for r in a["rows"]["two_terms"])
    for r in a["rows"]["two_terms"]:
        assert len(r["terms"]) == 2 and r["terms"][0][1] != r["terms"][1][1]  # two anchors


def test_sequence_eval_counts_steps_as_table3_does(tmp_path):
    from toolkit.cli import main

    assert main(["eval", "sequence", "--tasks", "1", "--json", "--out", str(tmp_path)]) == 0
    out = json.load(open(tmp_path / "sequence.json"))
    row = out["rows"]["2"][0]
    rates = out["by_length"]["2"]
    assert rates["tasks"] == 1 and rates["steps_tried"] == len(row["steps"])
    assert rates["task_placed"] == float(row["success"])
    assert rates["step_plan"] == np.mean([s["planned"] for s in row["steps"]])


def test_fig4_counts_stable_poses_where_the_planner_was_confident_with_a_pose_and_over_all(tmp_path, capsys):
    """eval fig4 counts stable poses among the scenes where the planner was confident (its pose's f
    above eps_f), among those with a pose and among all, from the same scenes."""
    from toolkit.cli import main
    from toolkit.eval.fig4 import stable_counts

    assert main(["eval", "fig4", "--scenes", "2", "--json", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    points = json.load(open(tmp_path / "fig4_points.json"))
    assert out["planned_n"] == len(points["planned"]) and out["scenes"] == len(points["samples"]) == 2
    assert out["confident_n"] == sum(f > C.EPS_F for _, f in points["planned"])
    assert out["paper"]["stable_of_confident"] == 0.95
    moved = out["planned_n"] - round(out["stable_found"] * out["scenes"])  # planned poses that moved
    assert sum(out["why_moved"].values()) == moved >= sum(out["why_moved_confident"].values())
    # the counting itself, on outcomes (confident, stable, stable and the goal holds)
    rows = [(True, True, True, None), (True, False, False, "seen short"), (False, True, False, None)]
    c = stable_counts(rows + [(False, False, False, "other")], 5)
    assert c["confident_n"] == 2 and c["stable_of_confident"] == 0.5 and c["stable_and_predicates_of_confident"] == 0.5
    assert c["stable_of_planned"] == 0.5 and c["stable_and_predicates_of_planned"] == 0.25
    assert c["stable_found"] == 2 / 5 and c["stable_and_predicates"] == 1 / 5
    assert c["why_moved"] == {"other": 1, "seen short": 1} and c["why_moved_confident"] == {"seen short": 1}


def test_the_judge_says_why_a_pose_moved_from_the_ground_truth_at_the_pose():
    """Two boxes on the counter (box size s: 6 cm): box 1 set 2 cm into box 2, 2 cm into the
    counter, or half past the counter's side edge is told apart at the pose, before physics runs;
    a query the camera saw short is said to be so first."""
    import mujoco
    from helpers import two_box_world

    from toolkit.eval.judge import Settled, teleport_and_settle, why_moved

    w = two_box_world((0.5, 0.15, 0.0), (0.55, -0.05, 0.0))
    mujoco.mj_forward(w.model, w.data)
    o_i, o_j = w.data.xipos[w.body_ids[0]].copy(), w.data.xipos[w.body_ids[1]].copy()

    def at(target):  # box 1's centre to `target`
        return teleport_and_settle(w, 1, [(("near",), 2)], np.array([*(np.asarray(target) - o_j), 0.0]), o_j, o_i)

    into_box = at(o_j + [0.04, 0.0, 0.0])
    assert 0.015 < into_box.into_objects < 0.025 and why_moved(into_box, 0.0) == "into another object"
    sunk = at(o_i + [0.0, 0.0, -0.02])
    assert 0.015 < sunk.into_kitchen < 0.025 and sunk.into_objects == 0 and why_moved(sunk, 0.0) == "into the kitchen"
    edge = at([0.5, C.COUNTER_Y[1], o_i[2] + 0.001])
    assert edge.past_edge and not edge.stable and why_moved(edge, 0.0) == "past the counter's edge"
    assert not at(o_i + [0.0, 0.0, 0.001]).past_edge
    assert why_moved(Settled(False, 0.3, False, 0.05, 0.05, True), 0.03) == "seen short"
    assert why_moved(Settled(False, 0.3, False), 0.0) == "other"


def test_a_benchmark_says_which_machine_it_ran_on(capsys, monkeypatch):
    """Beside its figures, a benchmark gives the machine's CPU and the times of a fixed reference work
    (figures from two machines compare in their ratio), as JSON and as text."""
    from toolkit import sizes
    from toolkit.cli import main

    assert main(["bench", "pointnet", "--json"], sizes.quick()) == 0
    m = json.loads(capsys.readouterr().out)["machine"]
    assert m["cpu"] and m["cores"] >= 1 and m["threads"] == 2
    assert 0 < m["matmul_ms"] < 10_000 and 0 < m["python_loop_ms"] < 10_000
    assert main(["bench", "pointnet"], sizes.quick()) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith(f"machine: {m['cpu']}, {m['cores']} cores")
