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


OWN = ("toolkit.world.predicates.relations", "toolkit.world.predicates.baseline", f"{__name__}.reference")


def reference(lo_i, hi_i, c_i, lo_j, hi_j, c_j) -> bool:
    """The toolkit's rule: predicates.relations' left_of with the baseline's thresholds."""
    return bool(P.relations(lo_i, hi_i, c_i, lo_j, hi_j, c_j, 1.0, P.BASELINE)[P.INDEX["left_of"]])


def _rule(lo_i, hi_i, c_i, lo_j, hi_j, c_j, side="boxes", axis=1, ties=False, level=True) -> bool:
    """left_of as the docstring states it, and as a mistake would state it instead: the centres
    compared in place of the boxes, the x axis in place of y, ties let through, no one-level test."""
    lt = (lambda a, b: a <= b) if ties else (lambda a, b: a < b)
    d, other = c_i - c_j, 1 - axis
    one_level = lt(abs(lo_i[2] - lo_j[2]), P.SAME_LEVEL_TOL) or not level
    near = lt(np.hypot(d[0], d[1]), P.DIRECTION_RANGE)
    beside = (
        abs(d[axis]) >= abs(d[other]) if not ties else abs(d[axis]) > abs(d[other]) or abs(d[axis]) == abs(d[other])
    )
    wholly = (
        c_i[axis] > c_j[axis] if side == "centres" else (lo_i[axis] >= hi_j[axis] if ties else lo_i[axis] > hi_j[axis])
    )
    return bool(one_level and near and beside and wholly)


MISTAKES = [
    (
        lambda *a: reference(*a[3:], *a[:3]),
        "a sign error: your left_of answers right_of. Left is +y (the robot's left): i is left of j when i's"
        " smallest y is larger than j's largest y",
    ),
    (
        lambda *a: _rule(*a, side="centres"),
        "you compared the centres only: i is left of j only when all of i lies on j's left, i's smallest y"
        " beyond j's largest y (boxes that overlap from the side are beside each other, not left)",
    ),
    (
        lambda *a: _rule(*a, axis=0),
        "a wrong axis: you judged left and right along x, which is forward (away from the robot); the robot's"
        " left is +y",
    ),
    (
        lambda *a: _rule(*a, ties=True),
        "at the edges you let a tie through: the rules are strict (bottoms under 3 cm apart, centres under"
        " 50 cm apart, i's smallest y larger than j's largest): use < and >, not <= and >=",
    ),
    (
        lambda *a: _rule(*a, level=False),
        "you left out the one-level test: objects whose bottoms are 3 cm or more apart in height are on"
        " different surfaces, and no direction holds between them",
    ),
]


def why(lo_i, hi_i, c_i, lo_j, hi_j, c_j) -> str:
    """The rule's reason, in numbers."""
    d = c_i - c_j
    level = abs(lo_i[2] - lo_j[2])
    if level >= P.SAME_LEVEL_TOL:
        return f"their bottoms are {100 * level:.1f} cm apart in height (one level needs under 3 cm)"
    if np.hypot(d[0], d[1]) >= P.DIRECTION_RANGE:
        return f"their centres are {100 * np.hypot(d[0], d[1]):.1f} cm apart (a direction holds only under 50 cm)"
    if abs(d[1]) < abs(d[0]):
        return f"they are {100 * abs(d[0]):.1f} cm apart in x but {100 * abs(d[1]):.1f} cm in y: in front or behind"
    gap = lo_i[1] - hi_j[1]
    if gap <= 0:
        return f"i's smallest y is {100 * -gap:.1f} cm short of j's largest y: i is not wholly on j's left"
    return f"same level, {100 * np.hypot(d[0], d[1]):.0f} cm apart, beside each other, i {100 * gap:.1f} cm to j's left"


def _boxes(task):
    obs = task.obs
    out = {}
    for k in np.unique(obs.labels):
        x = obs.points[obs.labels == k].astype(float)
        if k > 0 and len(x) >= P.C.MIN_VISIBLE_POINTS:
            out[int(k)] = (x.min(0), x.max(0), x.mean(0))
    return out


def _box(c, half=(0.05, 0.05, 0.05)):
    c = np.array(c, float)
    return c - half, c + half, c


def _made_up():
    """Boxes at the rule's edges (exact ties in binary fractions), overlapping, stacked and swapped."""
    wide = (0.05, 0.125, 0.05)
    return [
        ("two boxes a level apart by 2.9 cm", _box([0.5, 0.25, 0.05]), _box([0.5, 0.0, 0.021])),
        ("two boxes whose bottoms are exactly 3 cm apart", _box([0.5, 0.25, 0.08]), _box([0.5, 0.0, 0.05])),
        ("two boxes whose centres are exactly 50 cm apart", _box([0.5, 0.25, 0.05]), _box([0.5, -0.25, 0.05])),
        ("two boxes 51 cm apart", _box([0.5, 0.26, 0.05]), _box([0.5, -0.25, 0.05])),
        ("two boxes on an exact diagonal, as far beside as in front", _box([0.75, 0.25, 0.05]), _box([0.5, 0.0, 0.05])),
        ("two boxes on a diagonal, more in front than beside", _box([0.25, 0.125, 0.05]), _box([0.5, 0.0, 0.05])),
        ("two boxes that touch side by side (no gap)", _box([0.5, 0.125, 0.05]), _box([0.5, 0.025, 0.05])),
        ("two boxes 1 mm apart side by side", _box([0.5, 0.101, 0.05]), _box([0.5, 0.0, 0.05])),
        ("the same two boxes the other way round", _box([0.5, 0.0, 0.05]), _box([0.5, 0.101, 0.05])),
        (
            "a wide box whose centre is left of a box it overlaps",
            _box([0.5, 0.125, 0.05], wide),
            _box([0.5, 0.0, 0.05]),
        ),
        ("a box far ahead of another, both on the left-right line", _box([0.25, 0.0, 0.05]), _box([0.5, 0.0, 0.05])),
        ("a box on a shelf 20 cm up, left of a box below", _box([0.5, 0.25, 0.25]), _box([0.5, 0.0, 0.05])),
    ]


def cases() -> list:
    from .stage import tasks_with_goal

    out = [{"what": what, "args": (*bi, *bj)} for what, bi, bj in _made_up()]
    for s, task in tasks_with_goal(("left_of", "right_of"), 3):
        boxes = _boxes(task)
        for i in boxes:
            for j in boxes:
                if i != j:
                    what = f"the {task.names[i - 1]} (i) and the {task.names[j - 1]} (j) of task {s}"
                    out.append({"what": what, "args": (*boxes[i], *boxes[j])})
    return out


def matches(case, answer, want) -> bool:
    return isinstance(answer, (bool, np.bool_)) and bool(answer) == bool(want)


def judge(case, answer) -> tuple:
    truth, what = reference(*case["args"]), case["what"]
    if not isinstance(answer, (bool, np.bool_)):
        return False, f"for {what} you returned {answer!r}; return True or False"
    return bool(
        answer
    ) == truth, f"for {what} you said {bool(answer)}; by the rules it is {truth}: {why(*case['args'])}"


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
    from .stage import STAGE_TASKS, plan_beside, tasks_with_goal

    def rules(preset, predicates):
        preset.predicates = predicates
        return preset

    tasks = tasks_with_goal(("left_of", "right_of"), STAGE_TASKS)
    return plan_beside(
        tasks,
        lambda p: rules(p, StudentRules(student)),
        out,
        NUMBER,
        "exercise 03: your left_of as the planner's rule",
        reference=lambda p: rules(p, parts.RulePredicates()),
    )
