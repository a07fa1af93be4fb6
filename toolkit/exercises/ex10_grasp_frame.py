"""Exercise 10: a grasp's frame X_WG from its approach and closing directions, and its pregrasp."""

import numpy as np

from ..robot.hand import frame

NUMBER, NAME = "10", "grasp_frame"

STARTER = '''"""Exercise 10 (lesson 10, pick and place): a grasp's frame.

A grasp is the pose X_WG of the hand's tool point (between the fingertips) in the world.  The hand
comes in along its z axis (the approach) and closes its fingers along its y axis; a grasp candidate
gives an approach direction, a rough closing direction and the point to grasp.  The pregrasp is
the same pose backed off along the approach: X_WG with its origin moved by -back * z.

Grade it: python -m toolkit check 10 --file THIS_FILE
"""

import numpy as np


def grasp_frame(approach, closing, center) -> np.ndarray:
    """approach (3,), closing (3,) (not square to the approach, not unit), center (3,) -> X_WG (4, 4):

    z = approach, made unit;  y = closing with its part along z removed, made unit (so y is square
    to z);  x = y x z (a right-handed frame: x, y, z are the columns of the rotation);
    X_WG[:3, :3] = [x y z] as columns, X_WG[:3, 3] = center, X_WG[3] = (0, 0, 0, 1).

    Hints: y = closing - z * (closing @ z); np.cross; np.stack([x, y, z], 1) makes columns.
    """
    raise NotImplementedError
'''


def _inputs():
    g = np.random.default_rng(10)
    out = [("straight down, closing along x", np.array([0, 0, -1.0]), np.array([1.0, 0, 0]), np.array([0.5, 0, 0.1]))]
    out.append(
        (
            "straight down, a closing not square to it",
            np.array([0, 0, -2.0]),
            np.array([1.0, 0.5, 0.3]),
            np.array([0.6, 0.1, 0.05]),
        )
    )
    for k in range(4):
        out.append((f"a tilted approach (draw {k})", g.normal(size=3), g.normal(size=3), g.uniform(0, 0.6, 3)))
    return out


OWN = ("toolkit.robot.hand.frame",)


def _frame(approach, closing, center, rows=False, hand="right", square=True, unit=True) -> np.ndarray:
    """X_WG as the docstring states it, and as a mistake would build it instead: the axes as rows,
    a left-handed x, the closing not made square to the approach, the approach not made unit."""
    z = approach / np.linalg.norm(approach) if unit else np.asarray(approach, float)
    y = closing - z * (closing @ z) if square else np.asarray(closing, float)
    y = y / np.linalg.norm(y)
    x = np.cross(y, z) if hand == "right" else np.cross(z, y)
    X = np.eye(4)
    X[:3, :3] = np.stack([x, y, z], 0 if rows else 1)
    X[:3, 3] = center
    return X


MISTAKES = [
    (
        lambda a, c, p: _frame(a, c, p, rows=True),
        "your axes are rows: x, y and z are the rotation's columns (np.stack([x, y, z], 1))",
    ),
    (lambda a, c, p: _frame(a, c, p, hand="left"), "your frame is left-handed (x = z x y): take x = y x z"),
    (
        lambda a, c, p: _frame(a, c, p, square=False),
        "your y is not square to z: remove the closing's part along the approach before making it unit",
    ),
    (lambda a, c, p: _frame(a, c, p, unit=False), "your z is not unit: divide the approach by its norm"),
]


def cases() -> list:
    return [{"what": what, "args": (a, c, p)} for what, a, c, p in _inputs()]


def _matrix(answer):
    try:
        X = np.asarray(answer, float)
    except (TypeError, ValueError):
        return None
    return X if X.shape == (4, 4) else None


def matches(case, answer, want) -> bool:
    X = _matrix(answer)
    return X is not None and bool(np.allclose(X, want, atol=1e-6))


def judge(case, answer) -> tuple:
    what = case["what"]
    X, want = _matrix(answer), frame(*(np.copy(a) for a in case["args"]))
    if X is None:
        return False, f"{what}: return a 4x4 matrix, not {type(answer).__name__}"
    R = X[:3, :3]
    faults = []
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6):
        faults.append("its axes are not unit and square to each other")
    elif np.linalg.det(R) < 0:
        faults.append("it is left-handed (det -1)")
    off = [name for k, name in enumerate("xyz") if not np.allclose(R[:, k], want[:3, k], atol=1e-6)]
    said = f"{what}: your frame's " + (", ".join(off) + " columns differ from X_WG's" if off else "rotation is X_WG's")
    return matches(case, answer, want), said + (f"; {'; '.join(faults)}" if faults else "")


def pipeline(student, out):
    """A task's grasp candidates rebuilt with the student's frame: how many the arm reaches (placo),
    pregrasp and grasp, beside the toolkit's frames."""
    from ..eval.setup import job_ik
    from ..robot.grasp import candidates
    from ..robot.settings import MOTION
    from ..world import panda
    from .stage import tasks_with_goal

    ik, q_home = job_ik(), np.array(panda.PANDA_HOME)
    reached = {"toolkit": 0, "yours": 0}
    n = 0
    for _, task in tasks_with_goal(("left_of", "right_of"), 3):
        cloud = task.obs.points[task.obs.labels == task.query]
        for g in sorted(candidates(cloud), key=lambda g: -g.score)[:4]:
            n += 1
            X = g.X_WG
            for who, X_WG in (("toolkit", X), ("yours", np.asarray(student(X[:3, 2], X[:3, 1], X[:3, 3]), float))):
                pre = X_WG.copy()
                pre[:3, 3] -= MOTION.pregrasp * X_WG[:3, 2]
                p = ik.solve_any(pre, q_home)
                reached[who] += bool(p.ok and ik.solve(X_WG, p.q).ok)
    line = (
        f"of {n} grasp candidates the arm reaches pregrasp and grasp of {reached['yours']} with your frames"
        f" ({reached['toolkit']} with the toolkit's)"
    )
    return line, None
