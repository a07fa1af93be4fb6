import pytest
from helpers import two_box_world

from toolkit.world import predicates as P

# (predicate, pair, positive world, negative world); boxes are 6 cm cubes on the counter (z = 0)
CASES = {
    "left_of": ((1, 2), ((0.5, 0.15, 0), (0.5, 0.0, 0)), ((0.5, -0.15, 0), (0.5, 0.0, 0))),
    "right_of": ((1, 2), ((0.5, -0.15, 0), (0.5, 0.0, 0)), ((0.5, 0.15, 0), (0.5, 0.0, 0))),
    "in_front_of": ((1, 2), ((0.4, 0.0, 0), (0.6, 0.0, 0)), ((0.6, 0.0, 0), (0.4, 0.0, 0))),
    "behind": ((1, 2), ((0.6, 0.0, 0), (0.4, 0.0, 0)), ((0.4, 0.0, 0), (0.6, 0.0, 0))),
    "above": ((1, 2), ((0.5, 0.0, 0.06), (0.5, 0.0, 0)), ((0.5, 0.1, 0), (0.5, 0.0, 0))),
    "below": ((2, 1), ((0.5, 0.0, 0.06), (0.5, 0.0, 0)), ((0.5, 0.1, 0), (0.5, 0.0, 0))),
    "near": ((1, 2), ((0.5, 0.09, 0), (0.5, 0.0, 0)), ((0.5, 0.16, 0), (0.5, 0.0, 0))),
    "touching": ((1, 2), ((0.5, 0.06, 0), (0.5, 0.0, 0)), ((0.5, 0.07, 0), (0.5, 0.0, 0))),
    "centered": ((1, 2), ((0.5, 0.0, 0.06), (0.5, 0.0, 0)), ((0.5, 0.03, 0.06), (0.5, 0.0, 0))),
    "aligned": ((1, 2), ((0.5, 0.2, 0), (0.5, 0.0, 0)), ((0.6, 0.2, 0), (0.5, 0.0, 0))),
}


@pytest.mark.parametrize("name", P.PREDICATES)
def test_ground_truth_positive_and_negative(name):
    pair, pos, neg = CASES[name]
    idx = P.INDEX[name]
    assert P.ground_truth(two_box_world(*pos), [pair])[0, idx]
    assert not P.ground_truth(two_box_world(*neg), [pair])[0, idx]


def test_baseline_sees_clouds_only():
    from toolkit.world import sensing

    w = two_box_world((0.5, 0.15, 0), (0.5, 0.0, 0))
    with sensing.Sensor(w) as s:
        obs = s.observe()
    clouds = {k: obs.object_cloud(k) for k in (1, 2)}
    pred = P.baseline(clouds, [(1, 2), (2, 1)])
    assert pred[0, P.INDEX["left_of"]] and pred[1, P.INDEX["right_of"]]
    assert not pred[:, P.INDEX["aligned"]].any()  # the paper has no baseline rule for aligned
