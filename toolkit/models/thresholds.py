"""Per-predicate decision thresholds for p_rho, tuned on validation scenes.

p_rho is trained with positives up-weighted and close pairs over-drawn (train.py), so 0.5 is not
where its F1 peaks for the rare predicates (near, centered).  `python -m toolkit train thresholds
--val data/val` picks, for each predicate, the threshold with the best F1 on validation scenes
(generated with their own seed, neither trained on nor used by `eval table2`) and writes them to
checkpoints/relation_thresholds.json.  Table 2 reports the learned predictor both at 0.5 and at
these thresholds; the planner keeps its own goal threshold (config.EPS_RHO).
"""

import json
import os

import numpy as np

from .. import config as C
from .batches import load_scenes
from .metrics import f1, probabilities

GRID = np.round(np.arange(0.05, 0.96, 0.05), 2)  # our choice: thresholds tried
FILE = "relation_thresholds.json"


def tune(model, val_dir):
    """{predicate: threshold} with the best validation F1 (0.5 where a predicate has no positives)."""
    prob, truth = probabilities(model, load_scenes(val_dir))
    out = {}
    for k, p in enumerate(C.PREDICATES):
        scores = [f1(prob[:, k] > t, truth[:, k]) for t in GRID] if truth[:, k].any() else []
        out[p] = float(GRID[int(np.nanargmax(scores))]) if scores else 0.5
    return out


def save(folder, thresholds, val_dir, examples):
    path = os.path.join(folder, FILE)
    json.dump(
        {"thresholds": thresholds, "validation": {"dir": val_dir, "examples": examples}}, open(path, "w"), indent=1
    )
    return path


def load(folder):
    """The tuned thresholds as a (10,) array in PREDICATES order, or None when there is no file."""
    path = os.path.join(folder, FILE)
    if not os.path.exists(path):
        return None
    again = "; run `python -m toolkit train thresholds` to write it anew"
    try:
        with open(path) as fh:
            t = json.load(fh)["thresholds"]
        values = np.array([t[p] for p in C.PREDICATES], dtype=float)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path!r} is not valid JSON ({e}){again}") from None
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{path!r} does not hold a threshold for each of {', '.join(C.PREDICATES)}{again}") from None
    if not np.all((values > 0) & (values < 1)):
        raise ValueError(f"{path!r} holds thresholds outside 0 to 1{again}")
    return values
