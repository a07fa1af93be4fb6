"""Objects that keep their names: a scene sensed again is matched to the objects named before.

    seen = keep_names(before, after, moved={query: where_it_was_put})

`before` are the objects as they were named (names.Perceived), `after` the segments of a new view,
named afresh.  Each new segment is matched to the object it was by where it is and what it looks
like: the cost of a pair is its centroid's distance from where the object was expected (where it
stood, or, for an object the arm moved, where it was put), plus its difference in colour and in
height, each over its own scale.  The cheapest one-to-one matching is taken (the Hungarian method);
a pair dearer than MATCH_LIMIT is no match.  A matched segment takes the old object's name, colour
word and category, so a command about "the left red box" still names it after it moved.  A
segment matched to none is an object not seen before: it keeps its new name, made unique among
the names in use.  An object not seen in the new view is remembered with its old name
(`remembered`), and named so again once it is seen.
"""

import dataclasses

import numpy as np
from scipy.optimize import linear_sum_assignment

from .names import TELL_APART

PLACE_SCALE = 0.08  # our choice: 8 cm off where an object was expected costs 1
COLOUR_SCALE = 0.15  # our choice: a mean-RGB difference of 0.15 (0-1 scale) costs 1
HEIGHT_SCALE = 0.04  # our choice: 4 cm of height (a seen height changes as an object turns or hides)
MATCH_LIMIT = 3.0  # our choice: a pair dearer than this is two different objects


def pair_cost(old, new, expected=None) -> float:
    """The cost of saying `new` is `old`: place, colour and height, each over its scale."""
    where = np.asarray(old.centre if expected is None else expected, float)
    place = np.linalg.norm(np.asarray(new.centre, float) - where) / PLACE_SCALE
    colour = np.linalg.norm(np.subtract(new.rgb, old.rgb)) / COLOUR_SCALE
    return float(place + colour + abs(new.height - old.height) / HEIGHT_SCALE)


def match(before: list, after: list, moved: dict | None = None) -> dict:
    """{index in after: index in before} of the cheapest one-to-one matching within MATCH_LIMIT;
    moved: {old segment: the centroid where the arm put it}."""
    if not before or not after:
        return {}
    moved = moved or {}
    cost = np.array([[pair_cost(o, n, moved.get(o.segment)) for o in before] for n in after])
    rows, cols = linear_sum_assignment(cost)
    return {int(r): int(c) for r, c in zip(rows, cols) if cost[r, c] <= MATCH_LIMIT}


def _unique(new, known: list, taken: set) -> str:
    """new's name, or with a word that tells it from the object of that name (taller or shorter,
    left or right of it, as names.py tells objects apart) where the name is taken."""
    if new.name not in taken:
        return new.name
    other = next((p for p in known if p.name == new.name), None)
    words = list(TELL_APART)
    if other is not None:
        by_height = "tall" if new.height > other.height else "short"
        by_place = "left" if new.centre[1] > other.centre[1] else "right"
        words = [by_height, by_place] + words
    for word in words:
        if f"{word} {new.name}" not in taken:
            return f"{word} {new.name}"
    return new.name


def keep_names(before: list, after: list, moved: dict | None = None, remembered: list = ()) -> list:
    """`after` with each matched segment under its old name (see the module's docstring);
    `remembered`: objects named before and not seen in the last view, matched as `before` is."""
    known = list(before) + [r for r in remembered if all(r.name != b.name for b in before)]
    pairs = match(known, after, moved)
    taken = {p.name for p in known}
    out = []
    for n, new in enumerate(after):
        if n in pairs:
            old = known[pairs[n]]
            out.append(dataclasses.replace(new, name=old.name, colour=old.colour, category=old.category))
        else:
            out.append(dataclasses.replace(new, name=_unique(new, known, taken)))
            taken.add(out[-1].name)
    return out


def unseen(before: list, remembered: list, now: list) -> list:
    """The objects named so far that the view `now` does not show (remembered for a later view)."""
    names = {p.name for p in now}
    pool = list(before) + [r for r in remembered if all(r.name != b.name for b in before)]
    return [p for p in pool if p.name not in names]
