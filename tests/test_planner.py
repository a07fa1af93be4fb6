import numpy as np
import pytest
import torch

from toolkit import eval_planner as E, evaluate, parts
from toolkit.planner import find_placement
from toolkit.transform import place, transform_scene


@pytest.fixture(scope="module")
def models():
    return evaluate.load_models()


@pytest.fixture(scope="module")
def scene():
    return E.eval_scene(4)


def test_transform_moves_only_the_query_exactly():
    rng = np.random.default_rng(0)
    pts = rng.random((200, 3)).astype(np.float32)
    lab = np.repeat([0, 1, 2, 3], 50)
    q = pts[lab == 2]
    delta = np.array([[0.1, -0.2, 0.05, 0.7]], np.float32)
    anchor_c = pts[lab == 3].mean(0)
    moved = place(q, anchor_c, delta)[0].numpy()
    np.testing.assert_allclose(moved.mean(0), anchor_c + delta[0, :3], atol=1e-5)
    d0 = np.linalg.norm(q[:, None] - q[None], axis=-1)
    d1 = np.linalg.norm(moved[:, None] - moved[None], axis=-1)
    np.testing.assert_allclose(d0, d1, atol=1e-5)                  # rigid
    np.testing.assert_allclose(moved[:, 2] - moved[:, 2].mean(), q[:, 2] - q[:, 2].mean(), atol=1e-5)  # yaw only
    new_pts, new_lab = transform_scene(pts, lab, 2, moved)
    assert np.array_equal(new_pts[new_lab != 2], pts[lab != 2])     # the rest unchanged
    assert np.allclose(new_pts[new_lab == 2], moved)


class FarAway:
    """A sampler whose poses are all 10 m away: out of the camera's view."""

    def sample(self, ctx, n):
        return torch.tensor([[10.0, 0.0, 0.0, 0.0]]).repeat(n, 1)


def test_out_of_view_goal_returns_none_with_reason(models, scene):
    rel, disc = models
    p = parts.preset("no_discriminator", rel, disc)
    p.sampler = FarAway()
    res = find_placement(scene.problem, p, seed=0, budget=None)    # draws only: a loaded machine plans the same
    assert res.delta is None and res.reason == "no feasible sample"
    assert res.iterations and not res.iterations[0].feasible.any()


def test_unknown_predicate_is_a_clear_error(models, scene):
    scene.problem
    prob = scene.problem
    prob.goal = ("next_to",)
    with pytest.raises(ValueError, match="unknown predicate"):
        find_placement(prob, parts.preset("full_lf100", *models))


def test_same_seed_same_plan(models, scene):
    # no time budget in play: the budget is the one thing that makes a plan depend on the machine's speed
    a = find_placement(scene.problem, parts.preset("full_lf100", *models), seed=3, budget=None)
    b = find_placement(scene.problem, parts.preset("full_lf100", *models), seed=3, budget=None)
    assert a.reason == b.reason
    if a.found:
        assert np.array_equal(a.delta, b.delta)
    assert all(np.array_equal(x.samples, y.samples) for x, y in zip(a.iterations, b.iterations))


def test_spent_time_budget_returns_none_with_reason(models, scene):
    # the clock budget (plan, demo) stops before the first draw when it is already spent
    res = find_placement(scene.problem, parts.preset("full_lf100", *models), seed=0, budget=0.0)
    assert res.delta is None and res.reason == "time budget spent" and not res.iterations


@pytest.mark.parametrize("name", parts.PRESETS + parts.EXTRA_PRESETS)
def test_each_preset_runs(models, scene, name):
    res = find_placement(scene.problem, parts.preset(name, *models), seed=0, iters=2, max_draws=3)
    assert res.iterations and res.reason in ("ok", "no feasible sample", "time budget spent")
    if res.found:
        assert res.placed.shape == (128, 3)


def test_plan_on_simple_scene_holds_after_physics(models):
    """Two boxes on the counter; put one to the right of the other; check with physics + ground truth."""
    from helpers import two_box_world
    from toolkit import sensing
    from toolkit.placement import teleport_and_settle
    from toolkit.planner import Problem
    w = two_box_world((0.5, 0.15, 0.0), (0.55, -0.05, 0.0), s1=(0.06, 0.06, 0.08), s2=(0.08, 0.08, 0.06))
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    ok = 0
    for goal in ("right_of", "in_front_of"):
        prob = Problem(obs.points, obs.labels, 1, 2, (goal,), obs.camera)
        res = find_placement(prob, parts.preset("full_lf100", *models), seed=0)
        assert res.found, res.reason
        out = teleport_and_settle(w, 1, 2, (goal,), res.delta, res.o_j, res.query_centroid)
        ok += out.goal_holds and out.stable
    assert ok >= 1


def test_ranked_placements_start_with_the_best_and_are_feasible(models, scene):
    res = find_placement(scene.problem, parts.preset("full_lf100", *models), seed=1, budget=None)
    assert res.found
    ranked = res.ranked(5)
    assert np.array_equal(ranked[0], res.delta) and 1 <= len(ranked) <= 5
    assert np.array_equal(np.stack(ranked), res.rescored[:len(ranked)])     # in the order of the re-scored mean cost
    feasible = {tuple(d) for it in res.iterations for d, ok in zip(it.samples, it.feasible) if ok}
    assert all(tuple(d) in feasible for d in ranked)


def test_reach_keeps_placements_near_the_robot(models, scene):
    import dataclasses
    reach = 0.72        # this scene's goal is "behind" an anchor 57 cm out: its unconstrained best lies at 73 cm
    prob = dataclasses.replace(scene.problem, reach=reach)
    res = find_placement(prob, parts.preset("full_lf100", *models), seed=1, budget=None)
    assert any(it.feasible.any() for it in res.iterations)
    for it in res.iterations:                       # the placed centroid is o_j + delta_xyz
        assert np.all(np.linalg.norm((res.o_j + it.samples[it.feasible, :3])[:, :2], axis=1) < reach + 1e-4)


def test_reachable_goals_leave_out_spots_off_the_counter_or_out_of_reach():
    assert E.reachable_goals(np.array([0.45, 0.0, 0.05])) == E.GOALS          # mid-counter: all four
    back = E.reachable_goals(np.array([0.70, 0.0, 0.05]))                      # at the back of the counter
    assert "behind" not in back and "in_front_of" in back
    edge = E.reachable_goals(np.array([0.45, 0.52, 0.05]))                     # at the counter's left edge
    assert "left_of" not in edge and "right_of" in edge


def test_run_log_keeps_whole_rows_and_sets_aside_another_setup(tmp_path):
    from toolkit.runlog import RunLog
    path = tmp_path / "t.log.jsonl"
    log = RunLog(str(path), {"what": "x", "seed": 0})
    log.add(3, {"ok": np.bool_(True), "moved": np.float64(0.25)})
    log.add(4, {"ok": False, "moved": None})
    with open(path, "a") as fh:                       # a stop in the middle of writing a row
        fh.write('{"key": "5", "row": {"ok": tr')
    again = RunLog(str(path), {"what": "x", "seed": 0})
    assert again.resumed == 2 and 3 in again and 5 not in again
    assert again[3] == {"ok": True, "moved": 0.25}
    other = RunLog(str(path), {"what": "x", "seed": 1})          # other settings: start afresh
    assert other.resumed == 0 and (tmp_path / "t.log.jsonl.old").exists()
    fresh = RunLog(str(path), {"what": "x", "seed": 1}, resume=False)
    assert fresh.resumed == 0


def test_a_stopped_table1_resumes_to_the_table_a_whole_run_gives(tmp_path):
    """eval table1 stopped after one scene, run again for two, gives what one run for two gives."""
    import json
    import os
    from toolkit.__main__ import main
    base = ["eval", "table1", "--preset", "full_lf100,no_discriminator", "--json"]
    assert main(base + ["--scenes", "1", "--out", str(tmp_path / "a")]) == 0
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "a")]) == 0
    assert main(base + ["--scenes", "2", "--out", str(tmp_path / "b"), "--no-resume"]) == 0
    a, b = (json.load(open(tmp_path / d / "table1.json")) for d in "ab")
    assert a["scenes"] == b["scenes"] == 2
    assert a["rows"] == b["rows"] and a["variants"] == b["variants"]
    assert a["plot"].endswith("table1.png") and os.path.getsize(a["plot"]) > 10_000   # the bar chart
    lines = (tmp_path / "a" / "table1.log.jsonl").read_text().splitlines()
    assert len(lines) == 1 + 2 * 2                    # settings, then a row per scene and preset


def test_hidden_by_agrees_with_the_renderer():
    """A box moved by 18 cm in the cloud hides the counter points that a render with the box really
    there lacks (the patch under it and its shadow), and beyond them only a band under 2.5 cm wide (about four pixels)."""
    from scipy.spatial import cKDTree
    from helpers import two_box_world
    from toolkit import sensing
    from toolkit.occlusion import hidden_by
    a, b, far = (0.5, 0.12, 0.0), (0.5, -0.06, 0.0), (0.72, -0.35, 0.0)
    size = (0.08, 0.06, 0.12)
    views = []
    for spot in (a, b):
        with sensing.Sensor(two_box_world(spot, far, s1=size)) as s:
            views.append(s.observe(noise=False))
    seen, truth = views
    rest = seen.points[seen.labels != 1]
    moved = seen.points[seen.labels == 1] + np.subtract(b, a).astype(np.float32)
    query = torch.as_tensor(moved)[torch.randperm(len(moved), generator=torch.Generator().manual_seed(0))[:128]]
    hidden = hidden_by(seen.camera, query[None], torch.as_tensor(rest))[0].numpy()
    lacking = cKDTree(truth.points[truth.labels == 0]).query(rest)[0] > 1e-3   # not seen with the box at b
    near_b = np.hypot(rest[:, 0] - b[0], rest[:, 1] - b[1]) < 0.3
    truly = lacking & near_b & (seen.labels[seen.labels != 1] == 0)
    assert hidden.sum() > 100
    assert (hidden & truly).sum() / truly.sum() > 0.95                    # what the render lacks, it hides
    band = cKDTree(rest[truly]).query(rest[hidden & ~lacking])[0]
    assert band.max() < 0.025                                             # the rest lies at its edge
    assert not hidden[~near_b].any()


def test_discriminator_regions_leave_out_hidden_points():
    from toolkit.models import contact_region
    scene = torch.rand(500, 3)
    hidden = torch.zeros(2, 500, dtype=torch.bool)
    hidden[0, :250] = True
    reg = contact_region(scene, torch.full((2, 3), 0.5), 64, torch.Generator().manual_seed(0), hidden)
    pts = reg[0] + 0.5
    d = torch.cdist(pts, scene).amin(1)
    kept = torch.cdist(pts, scene[250:]).amin(1)
    assert torch.all((d < 1e-6) <= (kept < 1e-6))                        # every real point is from the kept half


def test_hiding_lets_f_tell_a_flat_move_from_a_floating_one(models):
    """The shipped f scores a box moved flat onto free counter higher once the counter points it
    would hide are left out, and still far above the same box raised 4 cm."""
    from helpers import two_box_world
    from toolkit import sensing
    from toolkit.planner import Problem, make_context
    with sensing.Sensor(two_box_world((0.5, 0.12, 0.0), (0.62, -0.3, 0.0), s1=(0.07, 0.07, 0.1))) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    problem = Problem(obs.points, obs.labels, 1, 2, ("left_of",), obs.camera)
    _, disc = models
    shown, seen = parts.DiscriminatorScore(disc), parts.DiscriminatorScore(disc, hide=False)
    scores = {"flat": [], "flat as seen": [], "raised": []}
    for seed in range(6):
        ctx = make_context(problem, seed)
        o_i = ctx.query.mean(0)
        flat = torch.cat([o_i - ctx.o_j + torch.tensor([0.0, -0.18, 0.0]), torch.zeros(1)])[None]
        raised = flat + torch.tensor([[0.0, 0.0, 0.04, 0.0]])
        for key, part, d in (("flat", shown, flat), ("flat as seen", seen, flat), ("raised", shown, raised)):
            scores[key].append(float(part(ctx, place(ctx.query, ctx.o_j, d), d)[0]))
    m = {k: np.mean(v) for k, v in scores.items()}
    assert m["flat"] > m["flat as seen"] + 0.1 and m["flat"] > 0.6 and m["raised"] < m["flat"] - 0.3, m


def test_pearson_interval_covers_the_true_correlation_as_often_as_it_says():
    """Figure 4's 95% bootstrap interval of r: over many sets of 100 pairs drawn with a true
    correlation of -0.3, the interval holds -0.3 in about 95% of sets; one pose that moved far
    widens it."""
    from toolkit.metrics import pearson_interval
    rng, rho, n, hits, sets = np.random.default_rng(0), -0.3, 100, 0, 300
    for k in range(sets):
        x = rng.normal(size=n)
        y = rho * x + np.sqrt(1 - rho ** 2) * rng.normal(size=n)
        lo, hi = pearson_interval(x, y, draws=1000, seed=k)
        assert lo < np.corrcoef(x, y)[0, 1] < hi
        hits += lo <= rho <= hi
    assert 0.90 < hits / sets < 0.98
    x, y = rng.normal(size=n), rng.normal(size=n)
    lo, hi = pearson_interval(x, y)
    x[0], y[0] = 30.0, -30.0                                     # one outlier makes r led by one point
    lo2, hi2 = pearson_interval(x, y)
    assert hi2 - lo2 > 2 * (hi - lo)
    assert pearson_interval(x, y) == pearson_interval(x, y)     # the same seed, the same interval
    assert np.isnan(pearson_interval([1, 2, 3], [3, 1, 2])[0])
