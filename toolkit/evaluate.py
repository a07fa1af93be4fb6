"""Evaluations: `python -m toolkit eval table2|table1|fig4|table3 [--json]`.

table2: per-predicate F1 of the learned p_rho and of the rule baseline on held-out
scenes (3,000 ordered pairs), the %True/%False rows, the share of examples with
every predicate right, and the discriminator's ROC AUC (real vs shifted).
"""
import json
import os
import sys

import numpy as np
import torch

from . import config as C
from . import dataset, predicates
from . import examples as X

PAPER_T2 = {"learned": dict(zip(C.PREDICATES[:9], (0.92, 0.93, 0.74, 0.65, 0.90, 0.92, 0.88, 0.90, 0.70))),
            "baseline": dict(zip(C.PREDICATES[:9], (0.95, 0.95, 0.67, 0.87, 0.91, 0.94, 0.90, 0.31, 0.01))),
            "all_correct": {"learned": 0.694, "baseline": 0.585}}


def add_arguments(p):
    p.add_argument("what", choices=["table1", "table2", "table3", "fig4"])
    p.add_argument("--json", action="store_true")
    p.add_argument("--data", default="data/test", help="held-out scenes (table2); generated with seed 2 if missing")
    p.add_argument("--checkpoints", default="checkpoints")
    p.add_argument("--discriminator", default=None,
                   help="another discriminator file (path or name in --checkpoints), e.g. discriminator_edge.pt")
    p.add_argument("--examples", type=int, default=3000)
    p.add_argument("--scenes", type=int, default=None, help="scenes for table1 / fig4")
    p.add_argument("--preset", default=None, help="table1: these presets (comma-separated) instead of the paper's five")
    p.add_argument("--out", default="out/eval")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--support", action="store_true",
                   help="table1 / fig4: plan with pick and place's support check (ours, support.py), not the paper's planner")
    p.add_argument("--sets", type=int, default=1, help="table3: this many trial sets (seeds seed, seed+1, ...), pooled")
    from .occlusion import NO_HIDE_HELP
    p.add_argument("--no-hide", action="store_true", help="table1 / fig4 / table3: " + NO_HIDE_HELP)
    p.add_argument("--no-resume", action="store_true",
                   help="table1 / fig4 / table3: start afresh instead of resuming from <out>/<what>.log.jsonl")


def f1(pred, true):
    tp = np.sum(pred & true)
    denom = 2 * tp + np.sum(pred & ~true) + np.sum(~pred & true)
    return float(2 * tp / denom) if denom else float("nan")


def ensure_test_data(folder, scenes=6 if C.QUICK else 200):
    if not os.path.isdir(folder) or not any(n.startswith("shard_") for n in os.listdir(folder)):
        print(f"generating held-out test scenes in {folder} (seed 2)", file=sys.stderr)
        dataset.generate(folder, scenes, seed=2, workers=os.cpu_count() or 1)
    return folder


def relation_scores(model, scenes, n_examples=3000, seed=0, tuned=None):
    """Table 2: F1 of p_rho at 0.5 ("learned") and, given tuned thresholds (10,), at those
    ("learned_tuned"), and of the rule baseline, on the first n_examples ordered pairs of the
    held-out scenes (examples.load_scenes)."""
    from .thresholds import probabilities
    index = X.pair_index(scenes)[:n_examples]
    prob, truth = probabilities(model, scenes, n_examples, seed)
    base = []
    for s, r in index:
        sc = scenes[s]
        i, j = sc.pairs[r]
        base.append(predicates.baseline({i: sc.objects[i].numpy(), j: sc.objects[j].numpy()}, [(i, j)])[0])
    base = np.array(base)
    preds = {"learned": prob > 0.5, "baseline": base}
    if tuned is not None:
        preds["learned_tuned"] = prob > tuned
    out = {"examples": int(len(truth)), "f1": {who: {} for who in preds}, "true": {}, "false": {}}
    for k, p in enumerate(C.PREDICATES):
        for who, pr in preds.items():
            out["f1"][who][p] = f1(pr[:, k], truth[:, k]) if (who != "baseline" or p != "aligned") else None
        out["true"][p] = float(truth[:, k].mean())
        out["false"][p] = 1 - out["true"][p]
    nine = slice(0, 9)   # the baseline has no rule for "aligned": all-correct counts the paper's nine
    out["all_correct"] = {who: float((pr[:, nine] == truth[:, nine]).all(1).mean()) for who, pr in preds.items()}
    out["all_correct"]["learned_with_aligned"] = float((preds["learned"] == truth).all(1).mean())
    if tuned is not None:
        out["thresholds"] = dict(zip(C.PREDICATES, map(float, tuned)))
    return out


@torch.no_grad()
def discriminator_auc(model, scenes, n=1000, seed=0, hide=False):
    """ROC AUC of f on n real placements of the held-out scenes against 2-15 cm shifted ones (the
    paper's negatives), and (ours) against the same placements moved just past their support's
    edge (`examples.edge_shift`; objects on a stack left out). hide: f sees each region without
    the points its object would hide from the camera (as the planner shows it by default)."""
    from .metrics import roc_auc
    gen = torch.Generator().manual_seed(seed)
    idx = X.object_index(scenes)
    pick = torch.randint(len(idx), (n,), generator=gen)
    neg = torch.rand(n, generator=gen) < 0.5

    def scores_of(negative, edge=None):
        out = []
        for s0 in range(0, n, 100):
            sl = slice(s0, s0 + 100)
            q, reg = X.discriminator_batch(scenes, [idx[i] for i in pick[sl]], gen, negative[sl],
                                           None if edge is None else edge[sl], hide)
            out.append(torch.sigmoid(model(q, reg)).numpy())
        return np.concatenate(out)

    scores = scores_of(neg)
    real = scores[~neg.numpy()]
    has_edge = np.array([X.support_under(scenes[s], k) is not None for s, k in (idx[i] for i in pick)])
    edge_scores = scores_of(torch.ones(n, dtype=torch.bool), torch.ones(n, dtype=torch.bool))[has_edge]
    both = np.r_[real, edge_scores]
    return {"auc": roc_auc(scores, ~neg.numpy()), "examples": n,
            "accuracy": float(((scores > C.EPS_F) == ~neg.numpy()).mean()),
            "auc_edge": roc_auc(both, np.r_[np.ones(len(real), bool), np.zeros(len(edge_scores), bool)]),
            "edge_examples": int(len(edge_scores)), "edge_rejected": float((edge_scores <= C.EPS_F).mean())}


def model_metrics(name, model, test_dir, hide=False):
    scenes = X.load_scenes(test_dir)
    if name == "relation":
        r = relation_scores(model, scenes)
        return {"examples": r["examples"], "f1": r["f1"]["learned"], "all_correct": r["all_correct"]["learned"]}
    return {**discriminator_auc(model, scenes, hide=hide), "hide": hide}


def model_paths(folder=None, discriminator=None):
    """The relation/prior file and the discriminator file that load_models reads."""
    folder = folder or os.environ.get("TOOLKIT_CHECKPOINTS", "checkpoints")
    path = os.path.join(folder, "discriminator.pt")
    if discriminator:
        path = discriminator if os.path.exists(discriminator) else os.path.join(folder, discriminator)
    return os.path.join(folder, "relation.pt"), path


def load_models(folder=None, discriminator=None):
    """The shipped relation/prior and discriminator (folder: $TOOLKIT_CHECKPOINTS or checkpoints/);
    discriminator: another discriminator file instead (a path, or a name in the folder), e.g.
    "discriminator_edge.pt", trained with edge negatives too."""
    from . import checkpoint
    from .models import Discriminator, RelationPrior
    rel_path, disc_path = model_paths(folder, discriminator)
    rel, _ = checkpoint.load(rel_path, RelationPrior())
    disc, _ = checkpoint.load(disc_path, Discriminator())
    return rel, disc


def table2(a):
    torch.set_num_threads(2)
    test = ensure_test_data(a.data)
    rel, disc = load_models(a.checkpoints, a.discriminator)
    from .thresholds import load as load_thresholds
    scenes = X.load_scenes(test)                                   # loaded once for both parts
    out = relation_scores(rel, scenes, a.examples, a.seed, tuned=load_thresholds(a.checkpoints))
    out["discriminator"] = discriminator_auc(disc, scenes, seed=a.seed)
    out["discriminator_hidden"] = discriminator_auc(disc, scenes, seed=a.seed, hide=True)   # as the planner shows f
    out["paper"] = PAPER_T2
    if a.json:
        print(json.dumps(out))
        return
    print(f"Table 2 on {out['examples']} held-out ordered pairs ({test}); paper in brackets")
    print(f"{'':10s}" + "".join(f"{p[:9]:>10s}" for p in C.PREDICATES))
    for who in [w for w in ("learned", "learned_tuned", "baseline") if w in out["f1"]]:
        row = []
        for p in C.PREDICATES:
            v, ref = out["f1"][who][p], PAPER_T2["learned" if who == "learned_tuned" else who].get(p)
            row.append(f"{'-' if v is None else f'{v:.2f}':>5s}" + (f"[{ref:.2f}]" if ref is not None else "     "))
        print(f"{who[:10]:10s}" + "".join(f"{r:>10s}" for r in row))
    for row in ("true", "false"):
        print(f"%{row:9s}" + "".join(f"{100 * out[row][p]:>9.1f}%" for p in C.PREDICATES))
    ac = out["all_correct"]
    print(f"all predicates correct: learned {100 * ac['learned']:.1f}% [69.4], baseline {100 * ac['baseline']:.1f}% [58.5]"
          f" (learned incl. aligned {100 * ac['learned_with_aligned']:.1f}%)")
    if "thresholds" in out:
        print(f"learned_tuned: p_rho at the thresholds tuned on validation scenes ({', '.join(f'{p} {t:.2f}' for p, t in out['thresholds'].items())});"
              f" all correct {100 * ac['learned_tuned']:.1f}%")
    d = out["discriminator"]
    print(f"discriminator ROC AUC {d['auc']:.3f} on {d['examples']} real vs 2-15 cm shifted placements")
    print(f"  and (ours) {d['auc_edge']:.3f} against {d['edge_examples']} placements moved just past their support's edge"
          f" ({100 * d['edge_rejected']:.0f}% of them at f <= {C.EPS_F})")
    d = out["discriminator_hidden"]
    print(f"  with the points each placement would hide left out, as the planner shows f (ours): AUC {d['auc']:.3f},"
          f" {d['auc_edge']:.3f} against the edge placements ({100 * d['edge_rejected']:.0f}% rejected)")


def main(a):
    if a.what == "table2":
        return table2(a)
    from . import eval_planner
    return getattr(eval_planner, a.what)(a)
