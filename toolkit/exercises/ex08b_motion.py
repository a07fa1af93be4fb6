"""Exercise 08b: the rigid motion M(delta) that moves the query to a candidate placement."""

import numpy as np

from ..planning.settings import DEFAULT_PRESET
from ..world.transform import motion, place

NUMBER, NAME = "08b", "motion"

STARTER = '''"""Exercise 08b (lesson 08, the planner): the rigid motion M(delta).

A candidate placement delta = (dx, dy, dz, dyaw) says where the query goes relative to the anchor:
its centroid lands at the anchor's centroid plus (dx, dy, dz), and it turns by dyaw about the
vertical through its own centroid.  Write that motion as a homogeneous 4x4 transform.

Grade it: python -m toolkit check 08b --file THIS_FILE
"""

import numpy as np


def motion(delta, o_i, o_j) -> np.ndarray:
    """delta (4,), o_i (3,): the query's centroid, o_j (3,): the anchor's -> M (4, 4) with
        p -> R_z(dyaw) (p - o_i) + o_j + (dx, dy, dz)
    for a point p of the query: M[:3, :3] = R_z(dyaw), M[:3, 3] the translation, M[3] = (0, 0, 0, 1).

    R_z(a) = [[cos a, -sin a, 0], [sin a, cos a, 0], [0, 0, 1]] turns counter-clockwise seen from above.
    Hints: write p -> R p + t and read t off the formula above.
    """
    raise NotImplementedError
'''


def _inputs():
    g = np.random.default_rng(88)
    out = [("no turn, the query set 10 cm left of the anchor", np.array([0, 0.1, 0, 0.0]), np.zeros(3), np.zeros(3))]
    out.append(
        (
            "a quarter turn about a centroid off the origin",
            np.array([0, 0, 0, np.pi / 2]),
            np.array([0.5, 0.2, 0.05]),
            np.array([0.5, 0.2, 0.05]),
        )
    )
    for k in range(4):
        delta = np.r_[g.normal(0, 0.1, 3), g.uniform(-np.pi, np.pi)]
        out.append((f"a random delta (draw {k})", delta, g.uniform(0.2, 0.8, 3), g.uniform(0.2, 0.8, 3)))
    return out


OWN = ("toolkit.world.transform.motion",)


def _motion(delta, o_i, o_j, sign=1.0, about="centroid", anchor=True, degrees=False) -> np.ndarray:
    """M(delta) as the docstring states it, and as a mistake would build it instead: turned the other
    way (the rotation transposed), o_i subtracted unturned (a turn about the world's origin) or
    not at all, without the anchor's centroid, the yaw read as degrees."""
    a = np.radians(delta[3]) if degrees else delta[3]
    c, s = np.cos(a), sign * np.sin(a)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    M = np.eye(4)
    M[:3, :3] = R
    M[:3, 3] = (o_j if anchor else 0.0) + delta[:3] - {"centroid": R @ o_i, "origin": o_i, "none": 0.0}[about]
    return M


MISTAKES = [
    (
        lambda d, i, j: _motion(d, i, j, sign=-1.0),
        "your rotation is transposed (it turns by -dyaw): R_z's first row is (cos, -sin, 0)",
    ),
    (
        lambda d, i, j: _motion(d, i, j, about="origin"),
        "you subtract o_i unturned: the query then turns about the world's origin; subtract R @ o_i, so that it"
        " turns about its own centroid",
    ),
    (
        lambda d, i, j: _motion(d, i, j, about="none"),
        "your translation leaves out the query's centroid: subtract R @ o_i, so that it turns about its centroid",
    ),
    (
        lambda d, i, j: _motion(d, i, j, anchor=False),
        "your translation leaves out o_j: delta is relative to the anchor's centroid",
    ),
    (lambda d, i, j: _motion(d, i, j, degrees=True), "you read dyaw as degrees: it is in radians, as every angle here"),
]


def cases() -> list:
    return [
        {"what": f"{what} (dyaw {delta[3]:.2f} rad)", "args": (delta, o_i, o_j)} for what, delta, o_i, o_j in _inputs()
    ]


def _matrix(answer):
    try:
        M = np.asarray(answer, float)
    except (TypeError, ValueError):
        return None
    return M if M.shape == (4, 4) else None


def matches(case, answer, want) -> bool:
    M = _matrix(answer)
    return M is not None and bool(np.allclose(M, want, atol=1e-6))


def judge(case, answer) -> tuple:
    what = case["what"]
    M, want = _matrix(answer), motion(*case["args"])
    if M is None:
        return False, f"{what}: return a 4x4 matrix, not {np.shape(answer) if answer is not None else None}"
    said = (
        f"{what}: you gave rotation {np.round(M[:3, :3], 3).tolist()} and translation {np.round(M[:3, 3], 4).tolist()};"
    )
    said += f" M(delta) is {np.round(want[:3, :3], 3).tolist()} and {np.round(want[:3, 3], 4).tolist()}"
    return matches(case, answer, want), said


def pipeline(student, out):
    """The planner's placement on a task, the query cloud moved by the student's M and by the planner's own."""
    from ..planning import Problem, find_placement, parts
    from .page import panel, placements_page
    from .stage import STAGE_TASKS, models, tasks_with_goal

    rel, disc = models()
    lines, panels = [], []
    for s, task in tasks_with_goal(("left_of", "right_of"), STAGE_TASKS):
        res = find_placement(Problem.of(task), parts.preset(DEFAULT_PRESET, rel, disc), seed=s)
        if not res.found:
            continue
        query = task.obs.points[task.obs.labels == task.query].astype(float)
        M = np.asarray(student(res.delta.astype(float), res.query_centroid, res.o_j), float)
        yours = query @ M[:3, :3].T + M[:3, 3]
        planner = place(query, res.o_j, res.delta[None], o_i=res.query_centroid)[0].numpy()
        off = 1000 * np.abs(yours - planner).max()
        lines.append(f"task {s}: your M moves the query's points at most {off:.2f} mm from the planner's")
        panels.append(panel(task, f"task {s}: {task.goal[0]}", {"toolkit": planner, "yours": yours}))
    page = placements_page(f"{out}/check_{NUMBER}.html", "exercise 08b: the placement moved by your M", lines, panels)
    return "; ".join(lines), page
