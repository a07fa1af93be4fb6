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


OWN = ("toolkit.models.metrics.f1",)


def _counts(pred, true):
    return int(np.sum(pred & true)), int(np.sum(pred & ~true)), int(np.sum(~pred & true))


def _ratio(top, bottom) -> float:
    return top / bottom if bottom else float("nan")


def _accuracy(p, t):
    return float(np.mean(p == t))


def _precision(p, t):
    tp, fp, _ = _counts(p, t)
    return _ratio(tp, tp + fp)


def _recall(p, t):
    tp, _, fn = _counts(p, t)
    return _ratio(tp, tp + fn)


def _jaccard(p, t):
    tp, fp, fn = _counts(p, t)
    return _ratio(tp, tp + fp + fn)


def _zero_when_undefined(p, t):
    return 0.0 if not sum(_counts(p, t)) else f1(p, t)


MISTAKES = [
    (_accuracy, "that is the accuracy: F1 = 2 TP / (2 TP + FP + FN) leaves out the true negatives"),
    (_precision, "that is the precision TP / (TP + FP); F1 is its harmonic mean with the recall"),
    (_recall, "that is the recall TP / (TP + FN); F1 is its harmonic mean with the precision"),
    (_jaccard, "that is TP / (TP + FP + FN) (the Jaccard index): F1 counts TP twice, 2 TP / (2 TP + FP + FN)"),
    (_zero_when_undefined, "with no positive at all (2 TP + FP + FN = 0) F1 is undefined: return nan, not 0"),
]


def cases() -> list:
    return [{"what": what, "args": (pred, true)} for what, pred, true in _arrays()]


def _number(answer):
    try:
        return float(answer)
    except (TypeError, ValueError):
        return None


def matches(case, answer, want) -> bool:
    got = _number(answer)
    if got is None:
        return False
    return (math.isnan(want) and math.isnan(got)) or (not math.isnan(want) and math.isclose(got, want, abs_tol=1e-9))


def judge(case, answer) -> tuple:
    what, (pred, true) = case["what"], case["args"]
    got, want = _number(answer), f1(pred, true)
    if got is None:
        return False, f"{what}: return a number, not {type(answer).__name__}"
    tp, fp, fn = _counts(pred, true)
    said = f"{what}: you said {got:.4f}, F1 is {want:.4f} (TP {tp}, FP {fp}, FN {fn})"
    return matches(case, answer, want), said
