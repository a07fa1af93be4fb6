"""The shipped checkpoints on a small held-out set: their scores, thresholds and p_rho's averaging."""

import os

import numpy as np
import pytest

from toolkit import config as C
from toolkit.models import batches as X
from toolkit.models import checkpoint, train
from toolkit.world import dataset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def held_out(tmp_path_factory):
    """A small fixed held-out set: 8 scenes with the test seed (2), none of them trained on."""
    out = tmp_path_factory.mktemp("held_out")
    dataset.generate(str(out), 8, seed=2, progress=False)
    return str(out)


CARD_F1 = {"left_of": 0.953, "right_of": 0.953, "in_front_of": 0.943, "behind": 0.943, "near": 0.971}  # the card's
CARD_AUC = {"discriminator.pt": 0.915, "discriminator_edge.pt": 0.918}  # the card's, against 2-15 cm shifts
CARD_MARGIN = 0.9  # 8 scenes (about 160 pairs) against the card's 3,000 pairs: a tenth of slack


def test_shipped_checkpoints_reach_their_targets_on_a_small_held_out_set(held_out):
    from toolkit.eval.table2 import PAPER_T2
    from toolkit.models import metrics
    from toolkit.models.checkpoint import load_models

    rel, disc = load_models(os.path.join(ROOT, "checkpoints"))
    scenes = X.load_scenes(held_out)
    r = metrics.relation_scores(rel, scenes, n_examples=3000)
    assert r["examples"] > 100
    assert r["all_correct"]["learned"] >= PAPER_T2["all_correct"]["learned"]
    assert r["all_correct"]["learned"] > r["all_correct"]["baseline"]
    for p in ("left_of", "right_of", "in_front_of", "behind", "near"):  # the predicates with enough positives here
        assert r["f1"]["learned"][p] >= CARD_MARGIN * CARD_F1[p], (p, r["f1"]["learned"][p])
    # touching's errors by the gap the camera shows add up to its confusion counts
    by_gap, conf = r["touching_by_seen_gap"], r["confusion"]["learned"]["touching"]
    assert sum(c["false_positives"] for c in by_gap.values()) == conf["false_positives"]
    assert sum(c["misses"] for c in by_gap.values()) == conf["misses"]
    assert sum(c["true"] + c["false"] for c in by_gap.values()) == r["examples"]
    d = metrics.discriminator_auc(disc, scenes, n=400)
    assert d["auc"] >= CARD_MARGIN * CARD_AUC["discriminator.pt"], d
    _, disc_edge = load_models(os.path.join(ROOT, "checkpoints"), "discriminator_edge.pt")
    e = metrics.discriminator_auc(disc_edge, scenes, n=400)  # trained with edge negatives too (ours)
    assert e["auc"] >= CARD_MARGIN * CARD_AUC["discriminator_edge.pt"]
    assert e["auc_edge"] > d["auc_edge"] and e["edge_rejected"] > d["edge_rejected"]
    assert (
        checkpoint.read(os.path.join(ROOT, "checkpoints", "discriminator_edge.pt"))["meta"]["edge_share"]
        == train.EDGE_NEG_SHARE
    )


def test_errors_are_counted_in_the_band_of_their_seen_gap():
    from toolkit.models.metrics import errors_by_seen_gap

    gaps = np.array([0.001, 0.005, 0.007, 0.03, 0.2])  # a band holds its lower edge: 5 mm is in 5-10 mm
    true = np.array([1, 1, 0, 1, 0], bool)
    pred = np.array([1, 0, 1, 0, 0], bool)
    out = errors_by_seen_gap(pred, true, gaps, bins=(0.005, 0.01, 0.02, 0.05))
    assert list(out) == ["<5mm", "5-10mm", "10-20mm", "20-50mm", ">50mm"]
    assert out["<5mm"] == {"true": 1, "false": 0, "false_positives": 0, "misses": 0}
    assert out["5-10mm"] == {"true": 1, "false": 1, "false_positives": 1, "misses": 1}
    assert out["20-50mm"]["misses"] == 1 and out[">50mm"] == {"true": 0, "false": 1, "false_positives": 0, "misses": 0}


def test_p_rho_on_seen_pairs_is_averaged_over_subsamples(held_out):
    """Two runs with other subsamples agree more closely on the mean over RELATION_DRAWS draws than
    on a single draw (the mean is what Table 2 scores), and a pair's reverse gets the converse answers."""
    from toolkit.models import metrics
    from toolkit.models.checkpoint import load_models

    rel, _ = load_models(os.path.join(ROOT, "checkpoints"))
    scenes = X.load_scenes(held_out)
    spread = {}
    for draws in (1, C.RELATION_DRAWS):
        (a, truth), (b, _) = (metrics.probabilities(rel, scenes, 200, seed, draws) for seed in (0, 1))
        assert a.shape == truth.shape and a.shape[1] == len(C.PREDICATES) and ((a >= 0) & (a <= 1)).all()
        spread[draws] = np.abs(a - b).mean()
    assert spread[C.RELATION_DRAWS] < 0.6 * spread[1], spread
    assert metrics.relation_scores(rel, scenes, 50, draws=2)["draws"] == 2
    # both orders are scored: a pair and its reverse get the converse answers
    sc = scenes[0]
    i, j = sc.pairs[0]
    both = rel.seen_relations([(sc.objects[i], sc.objects[j]), (sc.objects[j], sc.objects[i])]).numpy()
    converse = [C.PREDICATES.index(p) for p in C.CONVERSE]
    assert np.abs(both[0][converse] - both[1]).max() < 0.15, both


def test_thresholds_are_the_best_on_their_own_scenes_and_table2_uses_them(held_out, tmp_path):
    from toolkit.models import metrics, thresholds
    from toolkit.models.checkpoint import load_models

    rel, _ = load_models(os.path.join(ROOT, "checkpoints"))
    t = thresholds.tune(rel, held_out)
    assert set(t) == set(C.PREDICATES) and all(np.isclose(thresholds.GRID, v).any() for v in t.values())
    thresholds.save(str(tmp_path), t, held_out, 3000)
    r = metrics.relation_scores(rel, X.load_scenes(held_out), tuned=thresholds.load(str(tmp_path)))
    for p in C.PREDICATES:  # 0.5 is on the grid, so tuning cannot do worse there
        if r["true"][p] > 0:
            assert r["f1"]["learned_tuned"][p] >= r["f1"]["learned"][p] - 1e-9, p
    assert thresholds.load(str(tmp_path / "nowhere")) is None
    shipped = thresholds.load(os.path.join(ROOT, "checkpoints"))
    assert shipped is not None and shipped.shape == (len(C.PREDICATES),)
