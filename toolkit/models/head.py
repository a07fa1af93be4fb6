"""`train head`: p_rho trained again, long, on the frozen encoder e of a relation checkpoint.

The joint run (`train relation`) sees 6,000 batches of 64 pairs: enough for the encoders, which
are the costly part, but few passes for p_rho. Once e is frozen, p_rho's inputs (e(x_i), e(x_j)
and pair_features) cost one encoder call per cloud, so this stage computes them once for every
training pair (HEAD_DRAWS resamplings of each cloud) and for pairs with the query moved elsewhere
(batches.moved_batch, near and touching masked; HEAD_MOVED per natural example), then trains a
fresh p_rho on them for HEAD_EPOCHS epochs by plain BCE: unlike the joint run, it does not
up-weight the positives, so its probabilities are calibrated at 0.5 and it makes fewer false
positives. e, e_Z and pi are kept as they are; the checkpoint is rewritten in place.
"""

import json
import os
import sys
import time

import torch
from torch.nn import functional as F

from .. import __version__
from . import batches as X
from . import checkpoint, metrics
from .networks import EMBED, PAIR_FEATURES, RelationPrior, head, pair_features
from .train import MOVED_WEIGHT

HEAD_DRAWS = 2  # our choice: each training pair's clouds resampled twice
HEAD_MOVED = 0.4  # our choice: moved pairs, 0.4 per natural example (the joint run's batches: 16 per 64),
# their BCE counting MOVED_WEIGHT, as in the joint run
HEAD_EPOCHS = 32  # our choice: 32 passes (about 17,000 steps; 12 did worse on the validation scenes)
HEAD_BATCH = 256  # our choice
HEAD_LR = 1e-3  # our choice (AdamW, one-cycle)
CHUNK = 256  # pairs per encoder call while the inputs are computed


@torch.no_grad()
def head_inputs(model, scenes, index, draws, moved, gen):
    """p_rho's inputs [e(x_i), e(x_j), pair_features] (N, 2 EMBED + PAIR_FEATURES), the targets
    (N, 10) and the per-predicate weights (N, 10) of `draws` passes over the pairs in `index`
    and of `moved` moved pairs."""
    from tqdm import tqdm

    rows, ys, ws = [], [], []
    chunks = [(d, s0) for d in range(draws) for s0 in range(0, len(index), CHUNK)]
    chunks += [("moved", s0) for s0 in range(0, moved, CHUNK)]
    picks = torch.randint(len(index), (moved,), generator=gen) if moved else None
    for what, s0 in tqdm(chunks, desc="head inputs", file=sys.stderr):
        if what == "moved":
            xi, xj, rho, mask = X.moved_batch(scenes, [index[i] for i in picks[s0 : s0 + CHUNK]], gen)
            w = MOVED_WEIGHT * mask
        else:
            xi, xj, *_, rho, _ = X.relation_batch(scenes, index[s0 : s0 + CHUNK], gen)
            w = torch.ones_like(rho)
        h = model.e(torch.cat([xi, xj]))
        rows.append(torch.cat([h[: len(xi)], h[len(xi) :], pair_features(xi, xj)], 1))
        ys.append(rho)
        ws.append(w)
    return torch.cat(rows), torch.cat(ys), torch.cat(ws)


def fit_head(inputs, targets, weights, steps, gen):
    """A fresh p_rho trained by BCE (weighted per example and predicate, positives not up-weighted)
    on the precomputed inputs for `steps` batches."""
    from tqdm import tqdm

    p_rho = head([2 * EMBED + PAIR_FEATURES, 256, 128, targets.shape[1]])
    opt = torch.optim.AdamW(p_rho.parameters(), lr=HEAD_LR, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=HEAD_LR, total_steps=steps, pct_start=0.05)
    per_epoch = max(1, len(inputs) // HEAD_BATCH)
    p_rho.train()
    bar = tqdm(range(steps), desc="train head", file=sys.stderr)
    for step in bar:
        if step % per_epoch == 0:
            order = torch.randperm(len(inputs), generator=gen)
        i = order[(step % per_epoch) * HEAD_BATCH :][:HEAD_BATCH]
        bce = F.binary_cross_entropy_with_logits(p_rho(inputs[i]), targets[i], reduction="none")
        loss = (bce * weights[i]).sum() / weights[i].sum()
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % 200 == 0:
            bar.set_postfix(bce=f"{loss.item():.3f}")
    return p_rho.eval()


def train_head(data, out, init=None, test=None, seed=0, steps=None):
    """p_rho of the relation checkpoint `init` (default <out>/relation.pt) trained again on the
    scenes in `data` (module docstring); writes <out>/relation.pt with its scores on `test`."""
    torch.manual_seed(seed)
    t0 = time.time()
    init = init or os.path.join(out, "relation.pt")
    model, joint = checkpoint.load(init, RelationPrior())
    scenes = X.load_scenes(data)
    if not scenes:
        raise ValueError(f"{data!r} holds no scenes")
    gen = torch.Generator().manual_seed(seed)
    with_hulls = all(sc.hulls is not None for sc in scenes)
    index = X.pair_index(scenes)
    moved = round(HEAD_MOVED * HEAD_DRAWS * len(index)) if with_hulls else 0
    inputs, targets, weights = head_inputs(model, scenes, index, HEAD_DRAWS, moved, gen)
    steps = steps or HEAD_EPOCHS * max(1, len(inputs) // HEAD_BATCH)
    model.p_rho = fit_head(inputs, targets, weights, steps, gen)
    meta = {k: v for k, v in joint.items() if k != "head"}  # the joint run's settings and data
    meta["metrics"] = {}
    meta["head"] = {
        "init": init,
        "data": data,
        "steps": steps,
        "examples": len(inputs),
        "draws": HEAD_DRAWS,
        "moved": moved,
        "batch": HEAD_BATCH,
        "lr": HEAD_LR,
        "seed": seed,
        "seconds": round(time.time() - t0, 1),
        "code_version": __version__,
    }
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "relation.pt")
    checkpoint.save(path, model, meta)
    if test and os.path.isdir(test):
        meta["metrics"] = metrics.model_metrics("relation", model, test)
        checkpoint.save(path, model, meta)
    print(json.dumps({"checkpoint": path, "metrics": meta["metrics"], "head_seconds": meta["head"]["seconds"]}))
    return path
