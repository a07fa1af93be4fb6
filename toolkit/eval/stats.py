"""Statistics for the evaluations."""

import numpy as np


def pearson_interval(x, y, level: float = 0.95, draws: int = 2000, seed: int = 0) -> tuple:
    """Percentile bootstrap interval of Pearson's r between x and y: r over `draws` resamples of the
    pairs, with replacement. Figure 4's r on 100 scenes is led by the few poses that moved
    centimetres, so r is a noisy figure; Fisher's z would assume normal data, which these are not."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) <= 3:
        return float("nan"), float("nan")
    idx = np.random.default_rng(seed).integers(len(x), size=(draws, len(x)))
    X, Y = x[idx], y[idx]
    X, Y = X - X.mean(1, keepdims=True), Y - Y.mean(1, keepdims=True)
    den = np.sqrt((X * X).sum(1) * (Y * Y).sum(1))
    r = (X * Y).sum(1)[den > 0] / den[den > 0]  # a resample with no spread has no r
    lo, hi = np.percentile(r, [50 - 50 * level, 50 + 50 * level])
    return float(lo), float(hi)
