"""The category classifier (ours): what kind of object a segment is, from its cloud alone.

    logits = CategoryClassifier()(e(x), extents(x))

A small MLP on the object encoder's embedding e(x) (the relation model's encoder, frozen) and
the cloud's extents (its two footprint sides, longest first, and its height).  The categories
are the generator's training families; each held-out object belongs to one by its shape
(HELD_OUT_CATEGORY), which only grades the classifier: names never come from the simulator.

`python -m toolkit train classifier` trains it on a dataset's object clouds and scores it on
the held-out scenes and on the eight held-out objects, per category (checkpoints/classifier.pt).
"""

import json
import os
import sys
import time

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from .. import config as C
from ..sizes import FULL
from ..world import dataset, objects
from . import checkpoint
from .networks import EMBED, RelationPrior, resample

CATEGORIES = objects.FAMILIES
HELD_OUT_CATEGORY = {
    "sauce_bottle": "bottle",
    "cookie_box": "box",
    "red_mug": "mug",
    "juice_carton": "box",
    "macaroni_box": "box",
    "parmesan_can": "can",
    "mustard_bottle": "bottle",
    "large_pitcher": "mug",  # a tall cup with a handle
}
HIDDEN = 128  # our choice: the MLP's width
EPOCHS = 40  # our choice: passes over the training clouds
DRAWS = 3  # our choice: each training cloud is subsampled this many ways
HELD_OUT_TASKS = FULL.classifier_tasks
ENCODE_BATCH = 256


class CategoryClassifier(nn.Module):
    def __init__(self, embed=EMBED, hidden=HIDDEN, n=len(CATEGORIES)):
        super().__init__()
        self.mlp = nn.Sequential(
            nn.Linear(embed + 3, hidden),
            nn.ReLU(),
            nn.Dropout(0.1),
            nn.Linear(hidden, hidden),
            nn.ReLU(),
            nn.Linear(hidden, n),
        )

    def forward(self, h, ext):
        return self.mlp(torch.cat([h, ext * 10.0], -1))  # extents in decimetres


def extents(cloud: torch.Tensor) -> torch.Tensor:
    """(N, 3) -> (3,): the footprint's sides (longest first) and the height of the cloud's box."""
    span = cloud.max(0).values - cloud.min(0).values
    xy = torch.sort(span[:2], descending=True).values
    return torch.cat([xy, span[2:]])


def features(rel: RelationPrior, clouds: list, gen: torch.Generator | None = None) -> tuple:
    """e(x) (M, EMBED) and extents (M, 3) of a list of (N, 3) clouds, in batches."""
    hs, ext = [], []
    with torch.no_grad():
        for b in range(0, len(clouds), ENCODE_BATCH):
            chunk = [torch.as_tensor(c, dtype=torch.float32) for c in clouds[b : b + ENCODE_BATCH]]
            x = torch.stack([resample(c - c.mean(0), C.OBJ_POINTS, gen) for c in chunk])
            hs.append(rel.e(x))
            ext.append(torch.stack([extents(c) for c in chunk]))
    return torch.cat(hs), torch.cat(ext)


def classify(rel: RelationPrior, clf: CategoryClassifier, clouds: list) -> tuple:
    """(categories, probabilities (M, len(CATEGORIES))) of each cloud."""
    if not clouds:
        return [], np.zeros((0, len(CATEGORIES)))
    h, ext = features(rel, clouds, torch.Generator().manual_seed(0))
    with torch.no_grad():
        p = torch.softmax(clf(h, ext), -1).numpy()
    return [CATEGORIES[i] for i in p.argmax(1)], p


def dataset_clouds(folder: str) -> tuple:
    """Every object cloud with enough points in a dataset folder, and its family."""
    clouds, cats = [], []
    for rec in dataset.load(folder):
        for k, fam in enumerate(rec["families"], start=1):
            x = rec["obj_points"][rec["obj_labels"] == k]
            if len(x) >= C.MIN_VISIBLE_POINTS:
                clouds.append(x.astype(np.float32))
                cats.append(str(fam))
    return clouds, cats


def true_category(name: str) -> str:
    """A novel object's category: a held-out shape's by its shape, a YCB scan's from the YCB table
    (which may lie outside CATEGORIES: "fruit")."""
    from ..world import ycb

    return ycb.YCB[name][0] if name in ycb.YCB else HELD_OUT_CATEGORY[name]


def held_out_clouds(tasks: int = HELD_OUT_TASKS, object_set: str = C.OBJECT_SET, progress=None) -> tuple:
    """Clouds of the object set's novel objects as sensed in task scenes (seeds apart from the
    evaluations'), each one's category (true_category) and name; progress(), if given, after each scene."""
    from ..world import seeds
    from ..world.tasks import make_task

    clouds, cats, names = [], [], []
    for s in range(tasks):
        task = make_task(seeds.CLASSIFIER_TASKS + s, object_set=object_set)
        for k, name in enumerate(task.names, start=1):
            x = task.obs.object_cloud(k)
            if len(x) >= C.MIN_VISIBLE_POINTS:
                clouds.append(x.astype(np.float32))
                cats.append(true_category(str(name)))
                names.append(str(name))
        if progress is not None:
            progress()
    return clouds, cats, names


def accuracy(predicted: list, truth: list, groups: list | None = None) -> dict:
    """Overall accuracy, and per group (default: per true category): {"all": a, group: a, ...}."""
    groups = groups or truth
    out = {"all": float(np.mean([p == t for p, t in zip(predicted, truth)])) if truth else 0.0}
    for g in sorted(set(groups)):
        hits = [p == t for p, t, gg in zip(predicted, truth, groups) if gg == g]
        out[g] = float(np.mean(hits))
    out["count"] = {g: groups.count(g) for g in sorted(set(groups))}
    return out


def _fit(h, ext, y, gen) -> "CategoryClassifier":
    """The classifier fitted to encodings h (and cloud extents) with categories y, EPOCHS epochs."""
    from tqdm import tqdm

    clf = CategoryClassifier()
    opt = torch.optim.AdamW(clf.parameters(), lr=2e-3, weight_decay=1e-4)
    for _ in tqdm(range(EPOCHS), desc="train classifier", file=sys.stderr):
        clf.train()
        for idx in torch.randperm(len(y), generator=gen).split(256):
            loss = F.cross_entropy(clf(h[idx], ext[idx]), y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
    clf.eval()
    return clf


def train_classifier(
    data: str,
    out: str,
    relation: str,
    test: str | None = None,
    seed: int = 0,
    held_out_tasks: int = HELD_OUT_TASKS,
) -> str:
    """Train on the object clouds of `data` with the encoder of `relation`; write <out>/classifier.pt
    with its accuracy on `test` and on the held-out objects (sensed in `held_out_tasks` scenes)."""
    from tqdm import tqdm

    torch.manual_seed(seed)
    t0 = time.time()
    rel, _ = checkpoint.load(relation, RelationPrior())
    clouds, cats = dataset_clouds(data)
    if not clouds:
        raise ValueError(f"{data!r} holds no object clouds")
    gen = torch.Generator().manual_seed(seed)
    hs, ext = zip(*[features(rel, clouds, gen) for _ in tqdm(range(DRAWS), desc="encode clouds", file=sys.stderr)])
    h, ext = torch.cat(hs), torch.cat(ext)
    y = torch.tensor([CATEGORIES.index(c) for c in cats] * DRAWS)
    clf = _fit(h, ext, y, gen)
    meta = {
        "model": "classifier",
        "categories": list(CATEGORIES),
        "epochs": EPOCHS,
        "draws": DRAWS,
        "seed": seed,
        "relation": relation,
        "data": {"dir": data, "clouds": len(clouds), **dataset.read_meta(data)},
        "train_seconds": round(time.time() - t0, 1),
        "metrics": {},
    }
    path = os.path.join(out, "classifier.pt")
    checkpoint.save(path, clf, meta)
    if test and os.path.isdir(test):
        tc, tcat = dataset_clouds(test)
        meta["metrics"]["test_scenes"] = accuracy(classify(rel, clf, tc)[0], tcat)
    hc, hcat, hnames = held_out_clouds(held_out_tasks)
    predicted = classify(rel, clf, hc)[0]
    meta["metrics"]["held_out"] = accuracy(predicted, hcat)
    meta["metrics"]["held_out_by_object"] = accuracy(predicted, hcat, hnames)
    meta["train_seconds"] = round(time.time() - t0, 1)
    checkpoint.save(path, clf, meta)
    print(json.dumps({"checkpoint": path, "metrics": meta["metrics"], "train_seconds": meta["train_seconds"]}))
    return path


def load_classifier(path: str | None = None) -> tuple:
    """The relation model (its encoder) and the category classifier from a checkpoint folder."""
    rel_path, _ = checkpoint.model_paths(path)
    rel, _ = checkpoint.load(rel_path, RelationPrior())
    clf, _ = checkpoint.load(os.path.join(checkpoint.folder(path), "classifier.pt"), CategoryClassifier())
    return rel, clf
