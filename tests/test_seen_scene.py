"""planning/seen_scene.py: what the camera saw must hold a placed object up and leave room for it."""

import numpy as np
import pytest
import torch
from helpers import box

from toolkit import config as C
from toolkit.planning import seen_scene as support
from toolkit.world import scene as W
from toolkit.world import sensing
from toolkit.world.kitchen import BIG_BOX_SIZE, BIG_BOX_XY


@pytest.fixture(scope="module")
def seen_scene():
    """A 6 x 6 x 8 cm box (the query) and a 6 x 6 x 20 cm one on the counter, beside the large box."""
    spec = W.SceneSpec(
        [box(0.06, 0.06, 0.08), box(0.06, 0.06, 0.20, "tall")],
        np.array([[0.40, 0.30, 0.0, 0.0], [0.45, -0.35, 0.0, 0.0]]),
        big_box=True,
    )
    w = W.build_world(spec)
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    seen = support.SeenScene.from_cloud(obs.points, obs.labels, 1, obs.camera)
    return seen, obs.points[obs.labels == 1]


def _at(cloud, x, y, bottom):
    """The query's cloud moved (no turn) so that its box is centred at (x, y) with its bottom at `bottom`."""
    c = (cloud[:, :2].min(0) + cloud[:, :2].max(0)) / 2
    return torch.as_tensor(cloud + np.r_[x - c[0], y - c[1], bottom - cloud[:, 2].min()], dtype=torch.float32)


def _check(seen_scene, *placements):
    """The planner's test: the placed cloud's footprint and the ring around it."""
    seen, cloud = seen_scene
    feet = [support.footprint(_at(cloud, *p).numpy()) for p in placements]
    n, m = min(len(f[0]) for f in feet), min(len(f[1]) for f in feet)
    return support.held_up(
        seen,
        torch.stack([torch.as_tensor(f[0][:n]) for f in feet]),
        torch.stack([torch.as_tensor(f[1][:m]) for f in feet]),
    ).tolist()


def test_free_counter_and_the_box_top_hold_an_object(seen_scene):
    bx, by = BIG_BOX_XY
    assert _check(seen_scene, (0.35, 0.15, 0.0), (bx, by, BIG_BOX_SIZE[2])) == [True, True]


def test_floating_beside_the_large_box_is_refused(seen_scene):
    """At the height of the large box's top, 5 cm beside it: the counter is seen 20 cm below."""
    bx, by = BIG_BOX_XY
    side = by + BIG_BOX_SIZE[1] / 2 + 0.05
    assert _check(seen_scene, (bx, side, BIG_BOX_SIZE[2]), (bx, side, 0.0)) == [False, True]


def test_inside_the_large_box_is_refused(seen_scene):
    bx, by = BIG_BOX_XY
    front = bx - BIG_BOX_SIZE[0] / 2
    assert _check(seen_scene, (front + 0.01, by, 0.0), (front - 0.05, by, 0.0)) == [False, True]


def test_hanging_over_the_counter_edge_is_refused(seen_scene):
    """Centre 1 cm inside the counter's right edge (half the box hangs in the air); its seen side
    9 mm inside it (the object shifts in the hand: no drop within 1.5 cm); then 2.4 cm inside it."""
    edge = C.COUNTER_Y[0]
    assert _check(seen_scene, (0.40, edge + 0.01, 0.0), (0.40, edge + 0.035, 0.0), (0.40, edge + 0.05, 0.0)) == [
        False,
        False,
        True,
    ]


def test_footprint_fills_a_hollow_outline():
    """A ring of points (a pitcher's rim, seen from above) has a filled footprint, and a ring around it."""
    a = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    rim = np.stack([0.5 + 0.07 * np.cos(a), 0.07 * np.sin(a), np.full_like(a, 0.24)], 1)
    cloud = np.concatenate([rim, [[0.5, 0.0, 0.0]]])  # and one point at its bottom
    inner, ring = support.footprint(cloud)
    r_in = np.linalg.norm(inner[:, :2] - [0.5, 0.0], axis=1)
    r_ring = np.linalg.norm(ring[:, :2] - [0.5, 0.0], axis=1)
    assert r_in.max() < 0.0701 and (r_in < 0.03).sum() > 10  # the middle is filled
    assert r_ring.min() > 0.069 and r_ring.max() < 0.07 + support.SUPPORT_EDGE + 0.001
    assert np.all(inner[:, 2] == 0.0) and np.all(ring[:, 2] == 0.0)  # at the bottom


def test_the_counter_hidden_behind_a_tall_object_is_allowed(seen_scene):
    """Right behind the 20 cm box the camera cannot see the counter: unknown, not a drop."""
    seen, cloud = seen_scene
    spot = _at(cloud, 0.53, -0.35, 0.0)
    h = seen.below(spot)
    assert (~torch.isfinite(h)).float().mean() > 0.2  # much of its footprint was not seen ...
    assert support.held_up(seen, spot[None]).tolist() == [True]  # ... and is allowed


def test_the_planner_keeps_only_supported_placements(seen_scene):
    """With Problem.check_support, every feasible sample of every iteration passes the check."""
    from toolkit.models import load_models
    from toolkit.planning import Problem, find_placement, make_context, parts
    from toolkit.world.tasks import make_task
    from toolkit.world.transform import place

    scene = make_task(4, big_box=True)
    prob = Problem.of(scene, check_support=True)
    res = find_placement(prob, parts.preset("full_lf100", *load_models()), seed=0)
    ctx = make_context(prob, 0)
    for it in res.iterations:
        ok = it.feasible
        if ok.any():
            d = torch.as_tensor(it.samples[ok])
            inner, ring = (place(f, ctx.o_j, d, o_i=ctx.query.mean(0)) for f in ctx.footprint)
            assert support.held_up(ctx.seen, inner, ring).all()


def test_standing_height_sees_past_a_hidden_bottom():
    """A 20 cm box right behind a wider 16 cm one hides its lower part: its seen bottom is high, yet it stands
    on the counter; a box in the open stands at its seen bottom."""
    spec = W.SceneSpec(
        [box(0.06, 0.06, 0.20, "hidden"), box(0.06, 0.16, 0.16, "front"), box(0.06, 0.06, 0.08)],
        np.array([[0.56, -0.05, 0.0, 0.0], [0.47, -0.05, 0.0, 0.0], [0.40, 0.30, 0.0, 0.0]]),
    )
    w = W.build_world(spec)
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    seen_bottom = obs.points[obs.labels == 1][:, 2].min()
    assert seen_bottom > 0.02  # the camera misses its lower part ...
    assert abs(support.standing_height(obs.points, obs.labels, 1)) < 0.006  # ... the counter is at 0
    open_bottom = obs.points[obs.labels == 3][:, 2].min()
    assert support.standing_height(obs.points, obs.labels, 3) == pytest.approx(open_bottom, abs=0.006)


def test_standing_height_of_a_tall_box_seen_only_at_its_top():
    """A 24 cm box behind a 21 cm one shows the camera its top 9 cm (as the juice carton behind the
    large pitcher shows its top 3.5 cm): it still stands on the counter, not where its seen points end."""
    spec = W.SceneSpec(
        [box(0.06, 0.06, 0.24, "hidden"), box(0.06, 0.10, 0.21, "front")],
        np.array([[0.56, -0.05, 0.0, 0.0], [0.48, -0.05, 0.0, 0.0]]),
    )
    w = W.build_world(spec)
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    assert obs.points[obs.labels == 1][:, 2].min() > 0.12  # more than 12 cm of it hidden
    assert abs(support.standing_height(obs.points, obs.labels, 1)) < 0.006


def test_on_surface_sets_the_true_bottom_on_the_counter(seen_scene):
    """A placement whose bottom the planner put 1.5 cm into the counter is raised onto it; with 5 cm of
    the object hidden from the camera, its seen bottom ends 5 cm above the counter."""
    from toolkit.world.transform import place

    seen, cloud = seen_scene
    o_j = np.array([0.45, 0.0, 0.05])
    delta = np.r_[0.35 - o_j[0], 0.15 - o_j[1], 0.0, 0.3]
    delta[2] += (cloud.mean(0)[2] - cloud[:, 2].min()) - o_j[2] - 0.015  # its seen bottom at z = -1.5 cm
    for hidden in (0.0, 0.05):
        d = support.on_surface(seen, delta, support.footprint(cloud)[0], cloud.mean(0), o_j, hidden)
        placed = place(torch.as_tensor(cloud), torch.as_tensor(o_j, dtype=torch.float32), torch.as_tensor(d[None]))
        assert float(placed[0, :, 2].min()) == pytest.approx(hidden, abs=0.006)
        assert np.allclose(d[[0, 1, 3]], delta[[0, 1, 3]])  # only the height changes


def test_standing_height_at_the_counter_edge_above_the_open_drawer():
    """A box 5 cm from the counter's front edge, the open drawer right below it: it stands on the
    counter (the drawer's floor and the counter's front face are in the ring around it)."""
    spec = W.SceneSpec([box(0.06, 0.06, 0.08)], np.array([[C.COUNTER_X[0] + 0.05, -0.38, 0.0, 0.0]]), drawer_open=True)
    w = W.build_world(spec)
    with sensing.Sensor(w) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng(0))
    assert abs(support.standing_height(obs.points, obs.labels, 1)) < 0.012
