"""Training: `python -m toolkit train relation|head|discriminator|thresholds|classifier|all`.

relation      e, e_Z, p_rho and pi jointly (BCE on predicates + MDN NLL on delta), as the paper
head          p_rho again, long, on the frozen encoder of a relation checkpoint (head.py, ours)
discriminator f, with negatives made online by shifting the query 2-15 cm
thresholds    p_rho's per-predicate decision thresholds, tuned on the validation scenes (--val)
classifier    object categories on the frozen e(x) (classifier.py, ours)
all           all five, and f with edge negatives fine-tuned from f (discriminator_edge.pt);
              with --generate N it first makes fresh train/test/validation datasets
Progress bars, a fixed seed, resumable state every 200 steps, a training-curve PNG,
and a checkpoint with metadata (config, data, code version, metrics).
"""

import json
import os
import sys
import time
from dataclasses import dataclass

import numpy as np
import torch
from torch.nn import functional as F

from .. import __version__
from .. import config as C
from ..world import dataset
from . import batches as X
from . import checkpoint, metrics, thresholds
from .networks import EMBED, MDN_K, Discriminator, RelationPrior, mdn_log_prob

TRAIN_STEPS = {
    "relation": 6000,
    "discriminator": 24000,
}  # our choice: the shipped runs (37 + 70 min at 1 thread each here)
FINETUNE_STEPS = 6000  # our choice: `train ... --init CKPT` runs this many steps from CKPT's weights (same schedule)
TRAIN_BATCH = 64  # our choice
TRAIN_LR = 1e-3  # our choice (AdamW, cosine decay)
CLOSE_PAIR_DIST = 0.25  # our choice: pairs whose centroids are within 25 cm (18% of pairs, every near one) ...
CLOSE_PAIR_SHARE = 0.5  # ... make half of each relation batch (the prior's NLL is importance-weighted back)
MOVED_PAIRS = 16  # our choice: beside each relation batch, 16 pairs with the query's cloud moved elsewhere
# as the planner moves it (x_i (+) delta), labelled from the moved hull by the rules
MOVED_WEIGHT = 0.5  # ... and their BCE counts half as much as the natural pairs' (near and touching masked)
EDGE_NEG_SHARE = 0.3  # our choice: with `train discriminator --edge-negatives`, this share of the negatives
# is moved past its support's edge instead (checkpoints/discriminator_edge.pt)


def _pos_weight(scenes):
    y = np.concatenate([s.predicates for s in scenes]).astype(float)
    p = y.mean(0).clip(1e-3, 1)
    return torch.tensor(np.sqrt((1 - p) / p).clip(1, 5), dtype=torch.float32)  # our choice: sqrt balancing


def relation_loss(model, batch, pos_weight):
    """BCE on the predicates of every pair; the prior's NLL weighted so that the close pairs drawn
    more often (see _batches) count as often as in the data."""
    xi, xj, xi_own, xz, rho_in, rho, delta, w, moved = batch
    b = xi.shape[0]
    clouds = [xi, xj, xi_own] + ([moved[0], moved[1]] if moved is not None else [])
    h = model.e(torch.cat(clouds))  # one encoder call for all the object clouds
    hi, hj, hi_own = h[:b], h[b : 2 * b], h[2 * b : 3 * b]
    logits = model.relations_from_embeddings(hi, hj, xi, xj)
    bce = F.binary_cross_entropy_with_logits(logits, rho, pos_weight=pos_weight)
    nll = -(w * mdn_log_prob(*model.prior_from_embeddings(hi_own, hj, model.e_z(xz), rho_in), delta)).mean()
    loss, logs = bce + 0.05 * nll, {"bce": bce.item(), "nll": nll.item()}
    if moved is not None:  # the query moved elsewhere (models.batches.moved_batch)
        mi, mj, mrho, mask = moved
        m = mi.shape[0]
        mlogits = model.relations_from_embeddings(h[3 * b : 3 * b + m], h[3 * b + m :], mi, mj)
        mb = (
            F.binary_cross_entropy_with_logits(mlogits, mrho, pos_weight=pos_weight, reduction="none") * mask
        ).sum() / mask.sum()
        loss, logs["bce_moved"] = loss + MOVED_WEIGHT * mb, mb.item()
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
        close = torch.nonzero(torch.from_numpy(X.pair_distance(scenes, idx) < CLOSE_PAIR_DIST))[:, 0]
        n_close = int(TRAIN_BATCH * CLOSE_PAIR_SHARE) if len(close) else 0
        share = n_close / TRAIN_BATCH
        with_hulls = MOVED_PAIRS > 0 and all(sc.hulls is not None for sc in scenes)
        p_drawn = (1 - share) + share * len(idx) / max(len(close), 1) * torch.isin(torch.arange(len(idx)), close)
        while True:
            pick = torch.randint(len(idx), (TRAIN_BATCH - n_close,), generator=gen)
            if n_close:
                pick = torch.cat([pick, close[torch.randint(len(close), (n_close,), generator=gen)]])
            moved = None
            if with_hulls:  # pairs drawn uniformly, the query moved elsewhere
                rows = torch.randint(len(idx), (MOVED_PAIRS,), generator=gen)
                moved = X.moved_batch(scenes, [idx[i] for i in rows], gen)
            yield (*X.relation_batch(scenes, [idx[i] for i in pick], gen), 1.0 / p_drawn[pick], moved)
    else:
        idx = X.object_index(scenes)
        while True:
            pick = torch.randint(len(idx), (TRAIN_BATCH,), generator=gen)
            neg = torch.rand(TRAIN_BATCH, generator=gen) < 0.5
            edge = neg & (torch.rand(TRAIN_BATCH, generator=gen) < edge_share) if edge_share > 0 else None
            q, reg = X.discriminator_batch(scenes, [idx[i] for i in pick], gen, neg, edge, hide)
            yield q, reg, (~neg).float()  # 1 = a real placement, 0 = shifted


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


@dataclass
class TrainSettings:
    steps: int | None = None  # None: TRAIN_STEPS[model], or FINETUNE_STEPS from `init`
    seed: int = 0
    resume: bool = True  # go on from <out>/.<model>.state.pt when its run had the same length
    edge_negatives: bool = False  # discriminator: move EDGE_NEG_SHARE of the negatives past their support's edge (ours)
    hide: bool = False  # discriminator: regions without what the object hides from the camera (ours)
    init: str | None = None  # start from this checkpoint's weights (a fine-tune)
    auc_examples: int = C.AUC_EXAMPLES  # discriminator: placements of the held-out scenes its AUC is measured on


def _resume(state_path, run: dict, model, opt, sched, gen):
    """(first step, history, seconds spent) of a stopped run with the same settings (`run`: its
    length, seed, data, model options, code version), its state restored; a state of another run is
    refused with the difference named."""
    if not os.path.exists(state_path):
        return 0, [], 0.0
    try:
        st = torch.load(state_path, weights_only=True)
        was = json.loads(st.get("run", "{}"))
    except Exception as e:  # a damaged file: torch and pickle raise many kinds
        raise ValueError(
            f"the resume state {state_path!r} cannot be read ({type(e).__name__}); run again with --fresh"
        ) from None
    differ = [f"{k} {was.get(k)!r} (now {v!r})" for k, v in run.items() if was.get(k) != v]
    if differ:
        raise ValueError(
            f"{state_path!r} is the state of another run: {', '.join(differ)}; give its settings to resume it,"
            " or --fresh to start again"
        )
    try:
        model.load_state_dict(st["model"]), opt.load_state_dict(st["opt"]), sched.load_state_dict(st["sched"])
        gen.set_state(st["gen"])
    except Exception as e:
        raise ValueError(
            f"the resume state {state_path!r} does not fit this model ({type(e).__name__}); --fresh"
        ) from None
    print(f"resuming at step {st['step']}", file=sys.stderr)
    return st["step"], json.loads(st["history"]), float(st.get("seconds", 0.0))


def _loop(name, model, batches, steps, start, history, pos_weight, opt, sched, save_state):
    """The optimisation steps from `start`, with a progress bar; history gets the running losses."""
    from tqdm import tqdm

    model.train()
    bar = tqdm(range(start, steps), initial=start, total=steps, desc=f"train {name}", file=sys.stderr)
    running = {}
    for step in bar:
        batch = next(batches)
        loss, logs = relation_loss(model, batch, pos_weight) if name == "relation" else discriminator_loss(model, batch)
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
            save_state(step + 1)
    bar.close()
    model.eval()


def _meta(name, steps, s, edge_share, hide, data, scenes, seconds):
    """What a checkpoint records of its run: the settings, the data, the time, the model's sizes."""
    return {
        "model": name,
        "steps": steps,
        "edge_share": edge_share,
        "hide": hide,
        "init": s.init,
        "batch": TRAIN_BATCH,
        "lr": TRAIN_LR,
        "seed": s.seed,
        "data": {"dir": data, "scenes": len(scenes), **dataset.read_meta(data)},
        "train_seconds": round(seconds, 1),
        "code_version": __version__,
        "metrics": {},
        "config": {
            "OBJ_POINTS": C.OBJ_POINTS,
            "SCENE_POINTS_MODEL": C.SCENE_POINTS_MODEL,
            "SCENE_RADIUS": C.SCENE_RADIUS,
            "EMBED": EMBED,
            "MDN_K": MDN_K,
        },
    }


def _run_settings(name, steps, s, edge_share, data) -> dict:
    """What decides a training run's weights: a stopped run resumes only with all of these the same."""
    meta = dataset.read_meta(data)
    return {
        "model": name,
        "steps": steps,
        "seed": s.seed,
        "data": os.path.abspath(data),
        "data_seed": meta["seed"],
        "data_scenes": meta["scenes"],
        "edge_share": edge_share,
        "hide": s.hide,
        "init": os.path.abspath(s.init) if s.init else None,
        "code_version": __version__,
    }


def _scenes(data: str) -> list:
    """The training scenes of the dataset folder `data` (a clear error now, not after training,
    where it holds none or its meta.json is off)."""
    scenes = [X.to_scene(r) for r in dataset.load(data)]
    if not scenes:
        raise ValueError(f"{data!r} holds no scenes")
    dataset.read_meta(data)
    return scenes


def _save_state(path, model, opt, sched, gen, where: dict, history: list, run: dict) -> None:
    """A stopped run's state (`where`: its step, steps and seconds so far), written to a temporary file
    and then renamed, so that a run stopped while writing keeps the old state."""
    state = {
        "model": model.state_dict(),
        "opt": opt.state_dict(),
        "sched": sched.state_dict(),
        "gen": gen.get_state(),
        **where,
        "history": json.dumps(history),
        "run": json.dumps(run),
    }
    torch.save(state, path + ".tmp")
    os.replace(path + ".tmp", path)


def train(name: str, data: str, out: str, test: str | None = None, settings: TrainSettings = TrainSettings()) -> str:
    """Train `name` ("relation" or "discriminator") on the dataset folder `data`; write <out>/<name>.pt
    (<out>/discriminator_edge.pt with edge negatives; with its scores on the held-out folder `test`,
    when there is one) and its training curve."""
    s = settings
    torch.manual_seed(s.seed)
    t0 = time.time()
    scenes = _scenes(data)
    steps = s.steps or (FINETUNE_STEPS if s.init else TRAIN_STEPS[name])
    model = RelationPrior() if name == "relation" else Discriminator()
    if s.init:
        checkpoint.load(s.init, model)
    opt = torch.optim.AdamW(model.parameters(), lr=TRAIN_LR, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=TRAIN_LR, total_steps=steps, pct_start=0.05)
    gen = torch.Generator().manual_seed(s.seed)
    os.makedirs(out, exist_ok=True)
    edge_share = EDGE_NEG_SHARE if name == "discriminator" and s.edge_negatives else 0.0
    stem = "discriminator_edge" if edge_share else name
    state_path = os.path.join(out, f".{stem}.state.pt")
    run = _run_settings(name, steps, s, edge_share, data)
    start, history, before = _resume(state_path, run, model, opt, sched, gen) if s.resume else (0, [], 0.0)

    def save_state(step):
        seconds = before + time.time() - t0
        where = {"step": step, "steps": steps, "seconds": seconds}
        _save_state(state_path, model, opt, sched, gen, where, history, run)

    hide = name == "discriminator" and s.hide
    batches = _batches(name, scenes, gen, edge_share, hide)
    _loop(name, model, batches, steps, start, history, _pos_weight(scenes), opt, sched, save_state)
    meta = _meta(name, steps, s, edge_share, hide, data, scenes, before + time.time() - t0)
    path = os.path.join(out, f"{stem}.pt")
    checkpoint.save(path, model, meta)  # saved before the metrics: nothing lost if they fail
    if test and os.path.isdir(test):
        meta["metrics"] = metrics.model_metrics(name, model, test, hide=hide, auc_examples=s.auc_examples)
        checkpoint.save(path, model, meta)
    if history:
        plot_curve(history, os.path.join(out, f"{stem}_curve.png"), f"{stem} training")
    print(json.dumps({"checkpoint": path, "metrics": meta["metrics"], "train_seconds": meta["train_seconds"]}))
    return path


def train_thresholds(val: str, out: str) -> str:
    """Tune p_rho's per-predicate thresholds (thresholds.py) on the validation folder `val` for the
    relation model in `out`, and write them beside it."""
    rel, _ = checkpoint.load(os.path.join(out, "relation.pt"), RelationPrior())  # f is not needed
    t = thresholds.tune(rel, val)
    path = thresholds.save(out, t, val, 3000)
    print(json.dumps({"thresholds": t, "file": path}))
    return path
