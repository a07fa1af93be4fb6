"""Exercise 03: one rule of the baseline, left_of, from two objects' boxes and centres."""

import numpy as np
import torch

from ..world import predicates as P

NUMBER, NAME = "03", "left_of"

STARTER = f'''"""Exercise 03 (lesson 03, predicates): the rule baseline's left_of.

The rule baseline (the paper's section 3.2) judges relations from the segmented clouds alone: each
object's axis-aligned box (lo, hi: the cloud's min and max corners) and its centre (the cloud's
mean).  The robot faces +x; its left is +y.  Write left_of(i, j): "object i is left of object j".

Grade it: python -m toolkit check 03 --file THIS_FILE
"""

import numpy as np

SAME_LEVEL = {P.SAME_LEVEL_TOL}  # m: the two bottoms (lo z) must be within this of each other (one surface)
IN_RANGE = {P.DIRECTION_RANGE}  # m: and the centres within this of each other in xy


def left_of(lo_i, hi_i, c_i, lo_j, hi_j, c_j) -> bool:
    """True when i is left of j.  Each argument is a (3,) array (x, y, z).  Left of holds when
    - the two stand on one level: |lo_i z - lo_j z| < SAME_LEVEL,
    - they are near enough: the xy distance of the centres is < IN_RANGE,
    - they are more beside each other than in front or behind: |dy| >= |dx|, d = c_i - c_j,
    - and i lies wholly on j's left: i's smallest y is larger than j's largest y.

    Hints: np.hypot(dx, dy); return a plain bool.
    """
    raise NotImplementedError
'''


def reference(lo_i, hi_i, c_i, lo_j, hi_j, c_j) -> bool:
    """The toolkit's rule: predicates.relations' left_of with the baseline's thresholds."""
    return bool(P.relations(lo_i, hi_i, c_i, lo_j, hi_j, c_j, 1.0, P.BASELINE)[P.INDEX["left_of"]])


def why(lo_i, hi_i, c_i, lo_j, hi_j, c_j) -> str:
    """The rule's reason, in numbers."""
    d = c_i - c_j
    level = abs(lo_i[2] - lo_j[2])
    if level >= P.SAME_LEVEL_TOL:
        return f"their bottoms are {100 * level:.1f} cm apart in height (one level needs under 3 cm)"
    if np.hypot(d[0], d[1]) >= P.DIRECTION_RANGE:
        return f"their centres are {100 * np.hypot(d[0], d[1]):.0f} cm apart (beyond 50 cm no direction holds)"
    if abs(d[1]) < abs(d[0]):
        return f"they are {100 * abs(d[0]):.1f} cm apart in x but {100 * abs(d[1]):.1f} cm in y: in front or behind"
    gap = lo_i[1] - hi_j[1]
    if gap <= 0:
        return f"i's smallest y is {100 * -gap:.1f} cm below j's largest y: they overlap from the side"
    return f"same level, {100 * np.hypot(d[0], d[1]):.0f} cm apart, beside each other, i {100 * gap:.1f} cm to j's left"


def _boxes(task):
    obs = task.obs
    out = {}
    for k in np.unique(obs.labels):
        x = obs.points[obs.labels == k].astype(float)
        if k > 0 and len(x) >= P.C.MIN_VISIBLE_POINTS:
            out[int(k)] = (x.min(0), x.max(0), x.mean(0))
    return out


def _made_up():
    """Boxes at the rule's edges: one level by 2.9 and 3.1 cm, 49 and 51 cm apart, diagonal, touching."""
    box = lambda c, h=0.05: (np.array(c) - h, np.array(c) + h, np.array(c, float))  # noqa: E731
    return [
        ("two boxes 2.9 cm apart in height", box([0.5, 0.2, 0.05]), box([0.5, 0.0, 0.021])),
        ("two boxes 3.1 cm apart in height", box([0.5, 0.2, 0.05]), box([0.5, 0.0, 0.019])),
        ("two boxes 49 cm apart", box([0.5, 0.29, 0.05]), box([0.5, -0.2, 0.05])),
        ("two boxes 51 cm apart", box([0.5, 0.31, 0.05]), box([0.5, -0.2, 0.05])),
        ("two boxes on a diagonal, more in front than beside", box([0.3, 0.15, 0.05]), box([0.5, 0.0, 0.05])),
        ("two boxes 1 mm apart side by side", box([0.5, 0.101, 0.05]), box([0.5, 0.0, 0.05])),
        ("the same two boxes the other way round", box([0.5, 0.0, 0.05]), box([0.5, 0.101, 0.05])),
    ]


def _pairs():
    from .stage import tasks_with_goal

    pairs = [(what, bi, bj) for what, bi, bj in _made_up()]
    for s, task in tasks_with_goal(("left_of", "right_of"), 3):
        boxes = _boxes(task)
        for i in boxes:
            for j in boxes:
                if i != j:
                    what = f"the {task.names[i - 1]} (i) and the {task.names[j - 1]} (j) of task {s}"
                    pairs.append((what, boxes[i], boxes[j]))
    return pairs


def diagnose(student):
    """A sign error named: the student's answers are right_of's on every pair."""
    pairs = _pairs()
    if all(bool(student(*bi, *bj)) == reference(*bj, *bi) for _, bi, bj in pairs):
        return (
            "a sign error: your left_of answers right_of on every pair. Left is +y (the robot's left): i is left"
            " of j when i's smallest y is larger than j's largest y"
        )
    return None


def cases(student):
    for what, bi, bj in _pairs():
        truth, got = reference(*bi, *bj), student(*bi, *bj)
        if not isinstance(got, (bool, np.bool_)):
            yield False, f"for {what} you returned {got!r}; return True or False"
            continue
        yield (
            bool(got) == truth,
            f"for {what} you said left_of is {bool(got)}; by the rules it is {truth}: {why(*bi, *bj)}",
        )


class StudentRules:
    """The planner's predicate scorer: the rule baseline, its left_of and right_of (j left of i) the student's."""

    def __init__(self, left_of):
        self.left_of = left_of

    def __call__(self, ctx, moved):
        anchor = ctx.anchor.numpy().astype(float)
        bj = (anchor.min(0), anchor.max(0), anchor.mean(0))
        rows = []
        for m in moved.numpy().astype(float):
            row = P.baseline({1: m, 2: anchor}, [(1, 2)])[0].astype(float)
            bi = (m.min(0), m.max(0), m.mean(0))
            row[P.INDEX["left_of"]], row[P.INDEX["right_of"]] = (
                bool(self.left_of(*bi, *bj)),
                bool(self.left_of(*bj, *bi)),
            )
            rows.append(row)
        return torch.tensor(np.array(rows), dtype=torch.float32)


def pipeline(student, out):
    """The planner scoring left_of and right_of by the student's rule, beside the toolkit's rules."""
    from ..planning import parts
    from .stage import plan_beside, tasks_with_goal

    def rules(preset, predicates):
        preset.predicates = predicates
        return preset

    tasks = tasks_with_goal(("left_of", "right_of"), 3)
    return plan_beside(
        tasks,
        lambda p: rules(p, StudentRules(student)),
        out,
        NUMBER,
        "exercise 03: your left_of as the planner's rule",
        reference=lambda p: rules(p, parts.RulePredicates()),
    )
