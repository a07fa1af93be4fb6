"""Training: `python -m toolkit train relation|discriminator|thresholds|all`.

relation      e, e_Z, p_rho and pi jointly (BCE on predicates + MDN NLL on delta), as the paper
discriminator f, with negatives made online by shifting the query 2-15 cm
thresholds    p_rho's per-predicate decision thresholds, tuned on the validation scenes (--val)
all           all three; with --generate N it first makes fresh train/test/validation datasets
Progress bars, a fixed seed, resumable state every 200 steps, a training-curve PNG,
and a checkpoint with metadata (config, data, code version, metrics).
"""
import json
import os
import sys
import time

import numpy as np
import torch
from torch.nn import functional as F

from . import __version__, checkpoint, dataset
from . import config as C
from . import examples as X
from .models import Discriminator, RelationPrior, mdn_log_prob


def add_arguments(p):
    p.add_argument("model", choices=["relation", "discriminator", "thresholds", "all"])
    p.add_argument("--data", default="data/train")
    p.add_argument("--test", default="data/test", help="held-out scenes for the metrics in the checkpoint")
    p.add_argument("--val", default="data/val", help="validation scenes for the thresholds (seed 3)")
    p.add_argument("--out", default="checkpoints")
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--generate", type=int, default=0, help="first generate this many fresh training scenes")
    p.add_argument("--no-resume", action="store_true")
    p.add_argument("--edge-negatives", action="store_true",
                   help="discriminator: move a share (EDGE_NEG_SHARE) of the negatives past their support's edge"
                        " (ours; checkpoints/discriminator_edge.pt); without it, the paper's negatives only")
    p.add_argument("--hide", action="store_true",
                   help="discriminator: leave out of each example's region the scene points its object would hide"
                        " from the camera, as the planner does (ours, occlusion.py; measured in checkpoints/README.md)")
    p.add_argument("--init", default=None, metavar="CKPT",
                   help="start from this checkpoint's weights (same model) instead of random ones: a fine-tune")


def _pos_weight(scenes):
    y = np.concatenate([s.predicates for s in scenes]).astype(float)
    p = y.mean(0).clip(1e-3, 1)
    return torch.tensor(np.sqrt((1 - p) / p).clip(1, 5), dtype=torch.float32)   # our choice: sqrt balancing


def relation_loss(model, batch, pos_weight):
    """BCE on the predicates of every pair; the prior's NLL weighted so that the close pairs drawn
    more often (see _batches) count as often as in the data."""
    xi, xj, xi_own, xz, rho_in, rho, delta, w, moved = batch
    b = xi.shape[0]
    clouds = [xi, xj, xi_own] + ([moved[0], moved[1]] if moved is not None else [])
    h = model.e(torch.cat(clouds))                    # one encoder call for all the object clouds
    hi, hj, hi_own = h[:b], h[b:2 * b], h[2 * b:3 * b]
    logits = model.relations_from_embeddings(hi, hj, xi, xj)
    bce = F.binary_cross_entropy_with_logits(logits, rho, pos_weight=pos_weight)
    nll = -(w * mdn_log_prob(*model.prior_from_embeddings(hi_own, hj, model.e_z(xz), rho_in), delta)).mean()
    loss, logs = bce + 0.05 * nll, {"bce": bce.item(), "nll": nll.item()}
    if moved is not None:                             # the query moved elsewhere (examples.moved_batch)
        mi, mj, mrho, mask = moved
        m = mi.shape[0]
        mlogits = model.relations_from_embeddings(h[3 * b:3 * b + m], h[3 * b + m:], mi, mj)
        mb = (F.binary_cross_entropy_with_logits(mlogits, mrho, pos_weight=pos_weight, reduction="none")
              * mask).sum() / mask.sum()
        loss, logs["bce_moved"] = loss + C.MOVED_WEIGHT * mb, mb.item()
    return loss, logs


def discriminator_loss(model, batch):
    q, reg, y = batch
    logits = model(q, reg)
    loss = F.binary_cross_entropy_with_logits(logits, y)
    return loss, {"bce": loss.item(), "acc": ((logits > 0).float() == y).float().mean().item()}


def _batches(name, scenes, gen, edge_share=0.0, hide=False):
    if name == "relation":
        # a share of each batch comes from the close pairs, where near, touching and centered are
        # decided; w = p_data / p_drawn is the importance weight that keeps the prior's NLL unbiased
        idx = X.pair_index(scenes)
        close = torch.nonzero(torch.from_numpy(X.pair_distance(scenes, idx) < C.CLOSE_PAIR_DIST))[:, 0]
        n_close = int(C.TRAIN_BATCH * C.CLOSE_PAIR_SHARE) if len(close) else 0
        share = n_close / C.TRAIN_BATCH
        with_hulls = C.MOVED_PAIRS > 0 and all(sc.hulls is not None for sc in scenes)
        p_drawn = (1 - share) + share * len(idx) / max(len(close), 1) * torch.isin(torch.arange(len(idx)), close)
        while True:
            pick = torch.randint(len(idx), (C.TRAIN_BATCH - n_close,), generator=gen)
            if n_close:
                pick = torch.cat([pick, close[torch.randint(len(close), (n_close,), generator=gen)]])
            moved = None
            if with_hulls:                  # pairs drawn uniformly, the query moved elsewhere
                rows = torch.randint(len(idx), (C.MOVED_PAIRS,), generator=gen)
                moved = X.moved_batch(scenes, [idx[i] for i in rows], gen)
            yield (*X.relation_batch(scenes, [idx[i] for i in pick], gen), 1.0 / p_drawn[pick], moved)
    else:
        idx = X.object_index(scenes)
        while True:
            pick = torch.randint(len(idx), (C.TRAIN_BATCH,), generator=gen)
            neg = torch.rand(C.TRAIN_BATCH, generator=gen) < 0.5
            edge = neg & (torch.rand(C.TRAIN_BATCH, generator=gen) < edge_share) if edge_share > 0 else None
            q, reg = X.discriminator_batch(scenes, [idx[i] for i in pick], gen, neg, edge, hide)
            yield q, reg, (~neg).float()          # 1 = a real placement, 0 = shifted


def plot_curve(history, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    steps = [h["step"] for h in history]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for key in history[0]:
        if key != "step":
            ax.plot(steps, [h[key] for h in history], label=key)
    ax.set_xlabel("step"), ax.set_title(title), ax.legend(), ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def train_one(name, a):
    from tqdm import tqdm
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    t0 = time.time()
    recs = dataset.load(a.data)
    if not recs:
        raise ValueError(f"{a.data!r} holds no scenes")
    scenes = [X.to_scene(r) for r in recs]
    meta_data = json.load(open(os.path.join(a.data, "meta.json")))
    steps = a.steps or (5 if C.QUICK else C.FINETUNE_STEPS if getattr(a, "init", None) else C.TRAIN_STEPS[name])
    model = RelationPrior() if name == "relation" else Discriminator()
    if getattr(a, "init", None):
        checkpoint.load(a.init, model)
        model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=C.TRAIN_LR, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=C.TRAIN_LR, total_steps=steps, pct_start=0.05)
    gen = torch.Generator().manual_seed(a.seed)
    os.makedirs(a.out, exist_ok=True)
    state_path = os.path.join(a.out, f".{name}.state.pt")
    start, history, before = 0, [], 0.0       # before: seconds spent by earlier parts of a resumed run
    if os.path.exists(state_path) and not a.no_resume:
        st = torch.load(state_path, weights_only=True)
        if st["steps"] == steps:
            model.load_state_dict(st["model"]), opt.load_state_dict(st["opt"]), sched.load_state_dict(st["sched"])
            gen.set_state(st["gen"])
            start, history, before = st["step"], json.loads(st["history"]), float(st.get("seconds", 0.0))
            print(f"resuming {name} at step {start}", file=sys.stderr)
    pw = _pos_weight(scenes)
    edge_share = C.EDGE_NEG_SHARE if name == "discriminator" and getattr(a, "edge_negatives", False) else 0.0
    hide = name == "discriminator" and bool(getattr(a, "hide", False))
    batches = _batches(name, scenes, gen, edge_share, hide)
    model.train()
    bar = tqdm(range(start, steps), initial=start, total=steps, desc=f"train {name}", file=sys.stderr)
    running = {}
    for step in bar:
        batch = next(batches)
        loss, logs = relation_loss(model, batch, pw) if name == "relation" else discriminator_loss(model, batch)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
        opt.step()
        sched.step()
        for k, v in logs.items():
            running[k] = 0.95 * running.get(k, v) + 0.05 * v
        bar.set_postfix({k: f"{v:.3f}" for k, v in running.items()})
        if (step + 1) % 25 == 0:
            history.append({"step": step + 1, **running})
        if (step + 1) % 200 == 0 or step + 1 == steps:
            torch.save({"model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
                        "gen": gen.get_state(), "step": step + 1, "steps": steps,
                        "history": json.dumps(history), "seconds": before + time.time() - t0}, state_path)
    bar.close()
    model.eval()
    metrics = {}
    meta = {"model": name, "steps": steps, "edge_share": edge_share, "hide": hide, "init": getattr(a, "init", None),
            "batch": C.TRAIN_BATCH, "lr": C.TRAIN_LR, "seed": a.seed,
            "data": {"dir": a.data, "scenes": len(scenes), **meta_data}, "train_seconds": round(before + time.time() - t0, 1),
            "code_version": __version__, "metrics": metrics,
            "config": {k: getattr(C, k) for k in ("OBJ_POINTS", "SCENE_POINTS_MODEL", "SCENE_RADIUS", "EMBED", "MDN_K")}}
    path = os.path.join(a.out, f"{name}.pt")
    checkpoint.save(path, model, meta)          # saved before the metrics: nothing lost if they fail
    if a.test and os.path.isdir(a.test):
        from . import evaluate
        meta["metrics"] = metrics = evaluate.model_metrics(name, model, a.test, hide=hide)
        checkpoint.save(path, model, meta)
    if history:
        plot_curve(history, os.path.join(a.out, f"{name}_curve.png"), f"{name} training")
    print(json.dumps({"checkpoint": path, "metrics": metrics, "train_seconds": meta["train_seconds"]}))
    return path


def train_thresholds(a):
    from . import evaluate, thresholds
    torch.set_num_threads(a.threads)
    if not os.path.isdir(a.val) or not any(n.startswith("shard_") for n in os.listdir(a.val)):
        print(f"generating validation scenes in {a.val} (seed 3)", file=sys.stderr)
        dataset.generate(a.val, 6 if C.QUICK else 200, seed=3, workers=os.cpu_count() or 1)
    rel, _ = evaluate.load_models(a.out)
    t = thresholds.tune(rel, a.val)
    path = thresholds.save(a.out, t, a.val, 3000)
    print(json.dumps({"thresholds": t, "file": path}))
    return path


def main(a):
    if a.generate:
        dataset.generate(a.data, a.generate, seed=1, workers=os.cpu_count() or 1)
        dataset.generate(a.test, max(50, a.generate // 12), seed=2, workers=os.cpu_count() or 1)
        dataset.generate(a.val, max(50, a.generate // 12), seed=3, workers=os.cpu_count() or 1)
    for name in (["relation", "discriminator", "thresholds"] if a.model == "all" else [a.model]):
        train_thresholds(a) if name == "thresholds" else train_one(name, a)
