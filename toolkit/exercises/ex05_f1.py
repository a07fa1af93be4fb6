"""Exercise 05: the F1 score Table 2 reports for each predicate."""

import math

import numpy as np

from ..models.metrics import f1

NUMBER, NAME = "05", "f1"

STARTER = '''"""Exercise 05 (lesson 05, the relation predictor): Table 2's F1.

Table 2 scores each predicate's predictions (p_rho > 0.5) over held-out pairs by F1, the harmonic
mean of precision and recall: it ignores the many pairs where the predicate is false and both say
so, which accuracy would count.

Grade it: python -m toolkit check 05 --file THIS_FILE
"""

import numpy as np


def f1(pred: np.ndarray, true: np.ndarray) -> float:
    """pred, true: boolean arrays of the same shape -> F1 = 2 TP / (2 TP + FP + FN).

    TP: predicted and true; FP: predicted, not true; FN: true, not predicted.  Where there is no
    positive at all (2 TP + FP + FN = 0) F1 is undefined: return float("nan").

    Hints: np.sum(pred & true); ~ negates a boolean array.
    """
    raise NotImplementedError
'''


def _arrays():
    g = np.random.default_rng(5)
    out = [
        ("every pair right", np.array([1, 0, 1, 0], bool), np.array([1, 0, 1, 0], bool)),
        ("no positive anywhere", np.zeros(6, bool), np.zeros(6, bool)),
        ("one true pair missed, nothing predicted", np.zeros(5, bool), np.eye(5, dtype=bool)[0]),
        ("many negatives, two positives, one found", np.eye(20, dtype=bool)[0], np.eye(20, dtype=bool)[:2].any(0)),
    ]
    for k in range(4):
        true = g.random(200) < 0.1 + 0.1 * k
        pred = np.where(g.random(200) < 0.85, true, ~true)
        out.append((f"200 pairs of which {true.sum()} true, predictions 85% right (draw {k})", pred, true))
    return out


def _why(pred, true, got) -> str:
    tp, fp, fn = int(np.sum(pred & true)), int(np.sum(pred & ~true)), int(np.sum(~pred & true))
    want = f1(pred, true)
    if not math.isnan(want):
        if np.isclose(got, np.mean(pred == true)):
            return f"that is the accuracy; F1 = 2 TP / (2 TP + FP + FN) with TP {tp}, FP {fp}, FN {fn}"
        if tp + fp and np.isclose(got, tp / (tp + fp)):
            return f"that is the precision TP / (TP + FP); F1 is 2 TP / (2 TP + FP + FN) (TP {tp}, FP {fp}, FN {fn})"
        if tp + fn and np.isclose(got, tp / (tp + fn)):
            return f"that is the recall TP / (TP + FN); F1 is 2 TP / (2 TP + FP + FN) (TP {tp}, FP {fp}, FN {fn})"
    return f"TP {tp}, FP {fp}, FN {fn}" + ("; with no positive at all F1 is undefined: nan" if math.isnan(want) else "")


def cases(student):
    for what, pred, true in _arrays():
        want = f1(pred, true)
        got = student(pred.copy(), true.copy())
        try:
            got = float(got)
        except (TypeError, ValueError):
            yield False, f"{what}: return a number, not {type(got).__name__}"
            continue
        ok = (math.isnan(want) and math.isnan(got)) or (not math.isnan(want) and math.isclose(got, want, abs_tol=1e-9))
        yield ok, f"{what}: you said {got:.4f}, F1 is {want:.4f}: {_why(pred, true, got)}"
