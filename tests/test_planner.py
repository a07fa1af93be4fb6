import numpy as np
import pytest
import torch

from toolkit.models import load_models
from toolkit.planning import ALL_PRESETS, PlannerSettings, Problem, find_placement, parts
from toolkit.world.tasks import make_task
from toolkit.world.transform import place, transform_scene

GOAL_TASK = 0  # a two-term task whose pose exists (world.goal_tasks)


@pytest.fixture(scope="module")
def models():
    return load_models()


@pytest.fixture(scope="module")
def scene():
    return make_task(4)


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
    np.testing.assert_allclose(d0, d1, atol=1e-5)  # rigid
    np.testing.assert_allclose(moved[:, 2] - moved[:, 2].mean(), q[:, 2] - q[:, 2].mean(), atol=1e-5)  # yaw only
    new_pts, new_lab = transform_scene(pts, lab, 2, moved)
    assert np.array_equal(new_pts[new_lab != 2], pts[lab != 2])  # the rest unchanged
    assert np.allclose(new_pts[new_lab == 2], moved)


class FarAway:
    """A sampler whose poses are all 10 m away: out of the camera's view."""

    def sample(self, ctx, n):
        return torch.tensor([[10.0, 0.0, 0.0, 0.0]]).repeat(n, 1)


def test_out_of_view_goal_returns_none_with_reason(models, scene):
    rel, disc = models
    p = parts.preset("no_discriminator", rel, disc)
    p.sampler = FarAway()
    res = find_placement(Problem.of(scene), p, seed=0)  # draws only: a loaded machine plans the same
    assert res.delta is None and res.reason.startswith("no feasible sample: of ")
    assert res.iterations and not res.iterations[0].feasible.any()


def test_unknown_predicate_is_a_clear_error(models, scene):
    prob = Problem.of(scene)
    prob.terms = ((("next_to",), prob.anchor),)
    with pytest.raises(ValueError, match="unknown predicate"):
        find_placement(prob, parts.preset("full_lf100", *models))


def test_same_seed_same_plan(models, scene):
    a = find_placement(Problem.of(scene), parts.preset("full_lf100", *models), seed=3)
    b = find_placement(Problem.of(scene), parts.preset("full_lf100", *models), seed=3)
    assert a.reason == b.reason
    if a.found:
        assert np.array_equal(a.delta, b.delta)
    assert all(np.array_equal(x.samples, y.samples) for x, y in zip(a.iterations, b.iterations))


def test_a_time_limit_is_a_safety_stop_that_says_so(models, scene):
    # the time limit is off by default; set (here spent at once), it stops before the first draw and says so
    p = parts.preset("full_lf100", *models)
    res = find_placement(Problem.of(scene), p, seed=0, settings=PlannerSettings(time_limit=1e-9))
    assert res.delta is None and "time limit" in res.reason and "safety stop" in res.reason and not res.iterations


@pytest.mark.parametrize("name", ALL_PRESETS)
def test_each_preset_runs(models, scene, name):
    res = find_placement(
        Problem.of(scene), parts.preset(name, *models), seed=0, settings=PlannerSettings(iters=2, max_draws=3)
    )
    assert res.iterations and (res.reason == "ok" or res.reason.startswith("no feasible sample"))
    if res.found:
        assert res.placed.shape == (128, 3)


def test_plan_on_simple_scene_holds_after_physics(models):
    """Two boxes on the counter; put one to the right of the other; check with physics + ground truth."""
    from helpers import two_box_world

    from toolkit.eval.judge import teleport_and_settle
    from toolkit.world import sensing

    w = two_box_world((0.5, 0.15, 0.0), (0.55, -0.05, 0.0), s1=(0.06, 0.06, 0.08), s2=(0.08, 0.08, 0.06))
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    ok = 0
    for goal in ("right_of", "in_front_of"):
        prob = Problem(obs.points, obs.labels, 1, [((goal,), 2)], obs.camera)
        res = find_placement(prob, parts.preset("full_lf100", *models), seed=0)
        assert res.found, res.reason
        out = teleport_and_settle(w, 1, prob.terms, res.delta, res.o_j, res.query_centroid)
        ok += out.goal_holds and out.stable
    assert ok >= 1


def test_ranked_placements_start_with_the_best_and_are_feasible(models, scene):
    res = find_placement(Problem.of(scene), parts.preset("full_lf100", *models), seed=1)
    assert res.found
    ranked = res.ranked(5)
    assert np.array_equal(ranked[0], res.delta) and 1 <= len(ranked) <= 5
    assert np.array_equal(np.stack(ranked), res.rescored[: len(ranked)])  # in the order of the re-scored mean cost
    feasible = {tuple(d) for it in res.iterations for d, ok in zip(it.samples, it.feasible) if ok}
    assert all(tuple(d) in feasible for d in ranked)


def test_reach_keeps_placements_near_the_robot(models, scene):
    import dataclasses

    reach = 0.72  # this scene's goal is "behind" an anchor 57 cm out: its unconstrained best lies at 73 cm
    prob = dataclasses.replace(Problem.of(scene), reach=reach)
    res = find_placement(prob, parts.preset("full_lf100", *models), seed=1)
    assert any(it.feasible.any() for it in res.iterations)
    for it in res.iterations:  # the placed centroid is o_j + delta_xyz
        assert np.all(np.linalg.norm((res.o_j + it.samples[it.feasible, :3])[:, :2], axis=1) < reach + 1e-4)


def test_discriminator_regions_leave_out_hidden_points():
    from toolkit.models.networks import contact_region

    scene = torch.rand(500, 3)
    hidden = torch.zeros(2, 500, dtype=torch.bool)
    hidden[0, :250] = True
    reg = contact_region(scene, torch.full((2, 3), 0.5), 64, torch.Generator().manual_seed(0), hidden)
    pts = reg[0] + 0.5
    d = torch.cdist(pts, scene).amin(1)
    kept = torch.cdist(pts, scene[250:]).amin(1)
    assert torch.all((d < 1e-6) <= (kept < 1e-6))  # every real point is from the kept half


def test_hiding_lets_f_tell_a_flat_move_from_a_floating_one(models):
    """The shipped f scores a box moved flat onto free counter higher once the counter points it
    would hide are left out, and still far above the same box raised 4 cm."""
    from helpers import two_box_world

    from toolkit.planning import Problem, make_context
    from toolkit.world import sensing

    with sensing.Sensor(two_box_world((0.5, 0.12, 0.0), (0.62, -0.3, 0.0), s1=(0.07, 0.07, 0.1))) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    problem = Problem(obs.points, obs.labels, 1, [(("left_of",), 2)], obs.camera)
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


def test_a_goal_over_two_anchors_holds_on_the_ground_truth():
    """The planner given two (predicate, anchor) terms finds a pose where both hold after physics."""
    from toolkit.eval.goals import goal_problem
    from toolkit.eval.judge import teleport_and_settle
    from toolkit.world.goal_tasks import make_goal_task

    rel, disc = load_models()
    task = make_goal_task(GOAL_TASK)
    assert task.exists and len({a for _, a in task.terms}) == 2
    res = find_placement(goal_problem(task), parts.preset("full_lf100", rel, disc), seed=0)
    assert res.found
    settled = teleport_and_settle(task.world, task.query, task.terms, res.delta, res.o_j, res.query_centroid)
    assert settled.goal_holds and settled.stable


def test_two_terms_are_scored_on_both_anchors():
    """Every feasible sample of a two-term plan passes eps_rho on both terms, which a one-term plan need not."""
    from toolkit.eval.goals import goal_problem
    from toolkit.planning.planner import make_context, score
    from toolkit.world.goal_tasks import make_goal_task

    rel, disc = load_models()
    task = make_goal_task(GOAL_TASK)
    p = parts.preset("full_lf100", rel, disc)
    both = make_context(goal_problem(task), 0)
    assert len(both.more) == 1 and not torch.equal(both.more[0].o_j, both.o_j)
    delta = p.sampler.sample(both, 200)
    _, _, gp, _, _ = score(both, p, delta, task.obs.camera)
    first = make_context(goal_problem(task, task.terms[:1]), 0)
    _, _, gp1, _, _ = score(first, p, delta, task.obs.camera)
    assert (gp <= gp1 + 1e-6).all()  # the min over more terms can only be lower


def test_f_scored_only_where_the_rest_holds_is_the_whole_batch_s_f_there(models):
    from toolkit.planning.planner import make_context, prior_sample, score

    rel, disc = models
    full = parts.preset("full_lf100", rel, disc)
    problem = Problem.of(make_task(4, object_set="ycb"))
    plain, fast = make_context(problem, 3), make_context(problem, 3)  # the same draws in both
    delta = prior_sample(plain, full.sampler, 100)
    assert torch.equal(delta, prior_sample(fast, full.sampler, 100))
    _, f, gp, ok, cost = score(plain, full, delta, problem.camera)
    _, f2, gp2, ok2, cost2 = score(fast, full, delta, problem.camera, every=False)
    scored = ~torch.isnan(f2)
    assert 0 < int(scored.sum()) < 100 and ok.any()  # some rows skipped, some feasible
    assert torch.equal(f[scored], f2[scored]) and torch.equal(gp, gp2) and torch.equal(ok, ok2)
    assert torch.equal(cost[ok], cost2[ok])  # bit for bit where the planner reads them
    assert torch.isnan(f2[~scored]).all() and not (ok & ~scored).any()
    assert torch.equal(torch.rand(3, generator=plain.gen), torch.rand(3, generator=fast.gen))  # draws in step
    res = find_placement(problem, full, seed=3)
    assert res.found and "f > eps_f" not in res.reason
