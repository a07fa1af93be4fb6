"""How well the models do on held-out scenes: F1 of the predicates (Table 2), ROC AUC of the
discriminator, and the small metrics they are made of (no extra dependencies).

The training command records these in each checkpoint; `eval table2` prints them beside the paper.
"""

import numpy as np
import torch

from .. import config as C
from ..world import predicates
from . import batches as X


def roc_auc(scores, positive) -> float:
    """Area under the ROC curve = P(score of a random positive > score of a random negative) (ties count half)."""
    scores, positive = np.asarray(scores, float), np.asarray(positive, bool)
    order = np.argsort(scores, kind="mergesort")
    ranks = np.empty(len(scores))
    s = scores[order]
    i = 0
    while i < len(s):  # average ranks over ties
        j = i
        while j + 1 < len(s) and s[j + 1] == s[i]:
            j += 1
        ranks[order[i : j + 1]] = (i + j) / 2 + 1
        i = j + 1
    npos, nneg = positive.sum(), (~positive).sum()
    if npos == 0 or nneg == 0:
        return float("nan")
    return float((ranks[positive].sum() - npos * (npos + 1) / 2) / (npos * nneg))


def f1(pred, true) -> float:
    """F1 of boolean predictions against the truth (nan where neither has a positive)."""
    tp = np.sum(pred & true)
    denom = 2 * tp + np.sum(pred & ~true) + np.sum(~pred & true)
    return float(2 * tp / denom) if denom else float("nan")


SEEN_GAP_BINS = (0.005, 0.01, 0.02, 0.05)  # our choice: the bands (m) of the seen clouds' closest distance
# in which Table 2 counts touching's errors


def seen_gap(xi, xj) -> float:
    """The closest distance (m) between two whole clouds: what the camera shows of a gap (two touching
    objects' clouds stand millimetres apart, more where the contact is hidden from the camera)."""
    return float(torch.cdist(torch.as_tensor(xi), torch.as_tensor(xj)).min())


def seen_gaps(scenes, index) -> np.ndarray:
    """seen_gap of each ordered pair in `index` of the scenes (batches.Scene)."""
    return np.array([seen_gap(*(scenes[s].objects[k] for k in scenes[s].pairs[r])) for s, r in index])


def errors_by_seen_gap(pred, true, gaps, bins=SEEN_GAP_BINS) -> dict:
    """Per band of the seen gap ("<5mm", "5-10mm", ..., ">50mm"): the pairs where the predicate is
    true and false, and the false positives and misses among them."""
    mm = [round(b * 1000) for b in bins]
    names = [f"<{mm[0]}mm"] + [f"{a}-{b}mm" for a, b in zip(mm[:-1], mm[1:])] + [f">{mm[-1]}mm"]
    band_of = np.searchsorted(np.asarray(bins), gaps, side="right")  # 0 .. len(bins)
    out = {}
    for n, name in enumerate(names):
        band = band_of == n
        out[name] = {
            "true": int((band & true).sum()),
            "false": int((band & ~true).sum()),
            "false_positives": int((band & pred & ~true).sum()),
            "misses": int((band & ~pred & true).sum()),
        }
    return out


@torch.no_grad()
def probabilities(model, scenes, n_examples=3000, seed=0, draws=C.RELATION_DRAWS):
    """p_rho and the truth on the first n_examples ordered pairs of the scenes (batches.Scene):
    each pair's mean over `draws` subsamples of its clouds and both its orders (seen_relations)."""
    index = X.pair_index(scenes)[:n_examples]
    gen = torch.Generator().manual_seed(seed)
    prob, truth = [], []
    for s0 in range(0, len(index), 64):
        rows = index[s0 : s0 + 64]
        clouds = [tuple(scenes[s].objects[k] for k in scenes[s].pairs[r]) for s, r in rows]
        prob.append(model.seen_relations(clouds, gen, draws).numpy())
        truth.append(np.array([scenes[s].predicates[r] for s, r in rows]) > 0.5)
    return np.concatenate(prob), np.concatenate(truth)


def relation_scores(model, scenes, n_examples=3000, seed=0, tuned=None, draws=C.RELATION_DRAWS):
    """Table 2: F1 of p_rho at 0.5 ("learned") and, given tuned thresholds (10,), at those
    ("learned_tuned"), and of the rule baseline, on the first n_examples ordered pairs of the
    held-out scenes (batches.load_scenes); p_rho on `draws` subsamples of each pair, both orders."""
    index = X.pair_index(scenes)[:n_examples]
    prob, truth = probabilities(model, scenes, n_examples, seed, draws)
    base = []
    for s, r in index:
        sc = scenes[s]
        i, j = sc.pairs[r]
        base.append(predicates.baseline({i: sc.objects[i].numpy(), j: sc.objects[j].numpy()}, [(i, j)])[0])
    base = np.array(base)
    preds = {"learned": prob > 0.5, "baseline": base}
    if tuned is not None:
        preds["learned_tuned"] = prob > tuned
    out = {"examples": int(len(truth)), "draws": draws, "f1": {who: {} for who in preds}, "true": {}, "false": {}}
    out["confusion"] = {who: {} for who in preds}  # per predicate: false positives and misses
    for k, p in enumerate(C.PREDICATES):
        for who, pr in preds.items():
            out["f1"][who][p] = f1(pr[:, k], truth[:, k]) if (who != "baseline" or p != "aligned") else None
            fp, fn = int((pr[:, k] & ~truth[:, k]).sum()), int((~pr[:, k] & truth[:, k]).sum())
            out["confusion"][who][p] = {
                "true_positives": int((pr[:, k] & truth[:, k]).sum()),
                "false_positives": fp,
                "misses": fn,
            }
        out["true"][p] = float(truth[:, k].mean())
        out["false"][p] = 1 - out["true"][p]
    nine = slice(0, 9)  # the baseline has no rule for "aligned": all-correct counts the paper's nine
    out["all_correct"] = {who: float((pr[:, nine] == truth[:, nine]).all(1).mean()) for who, pr in preds.items()}
    out["all_correct"]["learned_with_aligned"] = float((preds["learned"] == truth).all(1).mean())
    k = C.PREDICATES.index("touching")  # where the learned model errs on touching, by the gap the camera shows
    out["touching_by_seen_gap"] = errors_by_seen_gap(preds["learned"][:, k], truth[:, k], seen_gaps(scenes, index))
    if tuned is not None:
        out["thresholds"] = dict(zip(C.PREDICATES, map(float, tuned)))
    return out


@torch.no_grad()
def discriminator_auc(model, scenes, n=C.AUC_EXAMPLES, seed=0, hide=False, eps_f=C.EPS_F):
    """ROC AUC of f on n real placements of the held-out scenes against 2-15 cm shifted ones (the
    paper's negatives), and (ours) against the same placements moved just past their support's
    edge (`batches.edge_shift`; objects on a stack left out). hide: f sees each region without
    the points its object would hide from the camera (as the planner shows it by default)."""
    gen = torch.Generator().manual_seed(seed)
    idx = X.object_index(scenes)
    pick = torch.randint(len(idx), (n,), generator=gen)
    neg = torch.rand(n, generator=gen) < 0.5

    def scores_of(negative, edge=None):
        out = []
        for s0 in range(0, n, 100):
            sl = slice(s0, s0 + 100)
            q, reg = X.discriminator_batch(
                scenes, [idx[i] for i in pick[sl]], gen, negative[sl], None if edge is None else edge[sl], hide
            )
            out.append(torch.sigmoid(model(q, reg)).numpy())
        return np.concatenate(out)

    scores = scores_of(neg)
    real = scores[~neg.numpy()]
    has_edge = np.array([X.support_under(scenes[s], k) is not None for s, k in (idx[i] for i in pick)])
    edge_scores = scores_of(torch.ones(n, dtype=torch.bool), torch.ones(n, dtype=torch.bool))[has_edge]
    both = np.r_[real, edge_scores]
    return {
        "auc": roc_auc(scores, ~neg.numpy()),
        "examples": n,
        "accuracy": float(((scores > eps_f) == ~neg.numpy()).mean()),
        "auc_edge": roc_auc(both, np.r_[np.ones(len(real), bool), np.zeros(len(edge_scores), bool)]),
        "edge_examples": int(len(edge_scores)),
        "edge_rejected": float((edge_scores <= eps_f).mean()),
    }


def model_metrics(name, model, test_dir, hide=False, auc_examples=C.AUC_EXAMPLES):
    scenes = X.load_scenes(test_dir)
    if name == "relation":
        r = relation_scores(model, scenes)
        return {"examples": r["examples"], "f1": r["f1"]["learned"], "all_correct": r["all_correct"]["learned"]}
    return {**discriminator_auc(model, scenes, auc_examples, hide=hide), "hide": hide}
