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


def _why(X, want) -> str:
    R, W = X[:3, :3], want[:3, :3]
    if np.allclose(R, W.T, atol=1e-6):
        return "your axes are rows: x, y and z are the rotation's columns (np.stack([x, y, z], 1))"
    if (
        np.allclose(R[:, 2], W[:, 2], atol=1e-6)
        and np.allclose(R[:, 1], W[:, 1], atol=1e-6)
        and np.allclose(R[:, 0], -W[:, 0], atol=1e-6)
    ):
        return "your frame is left-handed (x = z x y): take x = y x z"
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6):
        return "your axes are not unit and square to each other: remove closing's part along z, then normalise"
    if not np.allclose(X[:3, 3], want[:3, 3]):
        return "the frame's origin is the grasp's center"
    return "compare each column with the docstring"


def cases(student):
    for what, a, c, p in _inputs():
        want = frame(a.copy(), c.copy(), p.copy())
        X = np.asarray(student(a.copy(), c.copy(), p.copy()), float)
        if X.shape != (4, 4):
            yield False, f"{what}: return a 4x4 matrix, not shape {X.shape}"
            continue
        yield np.allclose(X, want, atol=1e-6), f"{what}: {_why(X, want)}"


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
