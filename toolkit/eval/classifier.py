"""The category classifier on the novel objects: how often it names each category right.

    out = classifier_accuracy(setup, tasks=60)      # setup.object_set: "procedural" or "ycb"

Its objects are sensed in task scenes (models.classifier.held_out_clouds); each cloud is named
one of the classifier's six training families.  An object whose true category is one of those
(a can, a box, a bottle, a mug, a bowl, a cylinder) is graded right or wrong; the pitcher counts as
a mug (a tall cup with a handle).  Objects of no training family (the YCB fruit) cannot be named
right: they are not graded, and what they are named is counted instead.
"""

import sys
from collections import Counter

from ..models.classifier import CATEGORIES, accuracy, classify, held_out_clouds, load_classifier
from .setup import EvalSetup


def classifier_accuracy(setup: EvalSetup, tasks: int = 60) -> dict:
    """Accuracy over the graded clouds, per category and per object; the ungraded ones' names."""
    from tqdm import tqdm

    rel, clf = load_classifier(setup.checkpoints)
    bar = tqdm(total=tasks, desc=f"classifier on {setup.object_set}", unit="scene", file=sys.stderr)
    clouds, cats, names = held_out_clouds(tasks, setup.object_set, bar.update)
    bar.close()
    predicted = classify(rel, clf, clouds)[0] if clouds else []
    graded = [k for k, c in enumerate(cats) if c in CATEGORIES]
    pick = lambda xs, ks: [xs[k] for k in ks]  # noqa: E731
    outside = {}
    for k, c in enumerate(cats):
        if c not in CATEGORIES:
            outside.setdefault(names[k], Counter())[predicted[k]] += 1
    return {
        "objects": setup.object_set,
        "tasks": tasks,
        "clouds": len(clouds),
        "graded": len(graded),
        "by_category": accuracy(pick(predicted, graded), pick(cats, graded)),
        "by_object": accuracy(pick(predicted, graded), pick(cats, graded), pick(names, graded)),
        "ungraded_named_as": {n: dict(c.most_common()) for n, c in sorted(outside.items())},
    }


def format_classifier(out: dict) -> str:
    cat, obj = out["by_category"], out["by_object"]
    lines = [
        f"classifier on the {out['objects']} objects of {out['tasks']} scenes: {out['graded']} of"
        f" {out['clouds']} clouds graded, {100 * cat['all']:.1f}% named right",
        "by category:",
    ]
    lines += [f"  {c:10s} {100 * cat[c]:5.1f}%  ({n} clouds)" for c, n in cat["count"].items()]
    lines.append("by object:")
    lines += [f"  {o:22s} {100 * obj[o]:5.1f}%  ({n})" for o, n in obj["count"].items()]
    if out["ungraded_named_as"]:
        lines.append("not graded (no training family), named as:")
        for name, named in out["ungraded_named_as"].items():
            lines.append(f"  {name:22s} " + ", ".join(f"{c} {n}" for c, n in named.items()))
    return "\n".join(lines)
