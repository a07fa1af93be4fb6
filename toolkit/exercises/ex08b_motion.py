"""Exercise 08b: the rigid motion M(delta) that moves the query to a candidate placement."""

import numpy as np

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


def _why(M, want, delta, o_i, o_j) -> str:
    R = want[:3, :3]
    if np.allclose(M[:3, :3], R.T, atol=1e-6) and not np.allclose(R, R.T, atol=1e-6):
        return "your rotation is transposed (it turns by -dyaw): R_z's first row is (cos, -sin, 0)"
    if np.allclose(M[:3, :3], R, atol=1e-6):
        if np.allclose(M[:3, 3], o_j + delta[:3], atol=1e-6):
            return "your motion turns about the world's origin: subtract R @ o_i, so the query turns about its centroid"
        if np.allclose(M[:3, 3], delta[:3] - R @ o_i, atol=1e-6):
            return "your translation leaves out o_j: delta is relative to the anchor's centroid"
        return f"the rotation is right, the translation is {np.round(M[:3, 3], 4)}, not {np.round(want[:3, 3], 4)}"
    return "compare your rotation with R_z(dyaw) and your translation with o_j + delta_xyz - R o_i"


def cases(student):
    for what, delta, o_i, o_j in _inputs():
        want = motion(delta, o_i, o_j)
        M = np.asarray(student(delta.copy(), o_i.copy(), o_j.copy()), float)
        if M.shape != (4, 4):
            yield False, f"{what}: return a 4x4 matrix, not shape {M.shape}"
            continue
        yield np.allclose(M, want, atol=1e-6), f"{what} (dyaw {delta[3]:.2f} rad): {_why(M, want, delta, o_i, o_j)}"


def pipeline(student, out):
    """The planner's placement on a task, the query cloud moved by the student's M and by the planner's own."""
    from ..planning import Problem, find_placement, parts
    from .page import panel, placements_page
    from .stage import models, tasks_with_goal

    rel, disc = models()
    lines, panels = [], []
    for s, task in tasks_with_goal(("left_of", "right_of"), 3)[:2]:
        res = find_placement(Problem.of(task), parts.preset("full_lf100", rel, disc), seed=s)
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
