"""The planning problem and the planner's answer: what Algorithm 1 takes and what it returns.

problem = Problem.of(task)                  # the cloud Z, x_i, x_j, the goal rho_ij, the camera
result = find_placement(problem, preset)    # planner.py: a PlanResult, every iteration kept
"""

from dataclasses import dataclass, field

import numpy as np
import torch

from .. import config as C
from ..world import predicates as P
from ..world.sensing import Camera
from ..world.tasks import Task
from . import seen_scene


@dataclass
class Problem:
    points: np.ndarray  # (N, 3) segmented scene cloud Z
    labels: np.ndarray  # (N,)
    query: int  # segment id of x_i
    terms: tuple  # ((goal, anchor), ...): the predicate names that must hold of x_i and each anchor x_j,
    # e.g. ((("right_of",), 2),); the paper's goal is one term, several are ours (see make_context)
    camera: Camera  # for Pi (Eq. 5) and what a placed query hides
    reach: float | None = None  # if set, the placed centroid must lie this close (xy) to the robot's base
    check_support: bool = False  # if set, the placed cloud must be held up by, and clear of, the seen scene

    def __post_init__(self):
        self.terms = tuple((tuple(g), int(a)) for g, a in self.terms)

    @property
    def anchor(self) -> int:
        """x_j of the first term: the frame delta moves the query in (Algorithm 1's o_j)."""
        return self.terms[0][1]

    @property
    def goal(self) -> tuple:
        """The first term's predicates."""
        return self.terms[0][0]

    @staticmethod
    def of(task: Task, **kw) -> "Problem":
        """The planning problem a task poses, from what its camera saw."""
        return Problem(task.obs.points, task.obs.labels, task.query, [(task.goal, task.anchor)], task.obs.camera, **kw)


@dataclass
class Iteration:
    samples: np.ndarray  # (M, 4) every delta drawn this iteration
    feasible: np.ndarray  # (M,) bool: passed Eqs. 3-5
    realism: np.ndarray  # (M,) f, NaN where a sample failed another constraint first (planner.realism_where)
    goal_prob: np.ndarray  # (M,) min over goal predicates of p_rho
    cost: np.ndarray  # (M,) Eq. 1 (inf where infeasible)
    elites: np.ndarray  # indices into samples
    mean: np.ndarray  # (4,) fitted surrogate
    std: np.ndarray  # (4,)


@dataclass
class PlanResult:
    delta: np.ndarray | None  # best feasible delta, or None
    reason: str  # "ok", "no feasible sample: <which constraints failed how often>", or the time limit's message
    cost: float
    realism: float
    goal_prob: float
    placed: np.ndarray | None  # (Nq, 3) x_i (+) delta
    iterations: list = field(default_factory=list)
    seconds: float = 0.0
    o_j: np.ndarray = None
    query_centroid: np.ndarray = None
    rescored: np.ndarray = None  # (R, 4) the best candidates, in the order of their re-scored mean cost
    seen: object = None  # with check_support: the SeenScene the candidates were checked on ...
    footprint: tuple = None  # ... and the query's footprint (inner, ring), for execution

    @property
    def found(self):
        return self.delta is not None

    def ranked(self, k: int = 5) -> list:
        """Up to k feasible deltas: the re-scored candidates in order (the first is self.delta), then the
        other feasible ones, lowest cost first; execution falls back on them when the arm cannot reach the best."""
        if not self.found:
            return []
        first = [np.asarray(d) for d in (self.rescored if self.rescored is not None else [self.delta])]
        rows = [(c, tuple(d)) for it in self.iterations for d, c, ok in zip(it.samples, it.cost, it.feasible) if ok]
        rest = [np.array(d) for _, d in sorted(rows) if not any(np.allclose(d, x) for x in first)]
        return (first + rest)[:k]


def check_problem(problem: Problem) -> None:
    """A clear error for a problem the planner cannot take: ids, goal and clouds are checked."""
    labels = np.asarray(problem.labels)
    ids = sorted(int(k) for k in np.unique(labels) if k > 0)
    roles = [("query", problem.query)] + [("anchor", a) for _, a in problem.terms]
    for role, k in roles:
        if k not in ids:
            raise ValueError(
                f"{role} {k} is not an object in the scene; its objects are segments {ids}"
                + (" (segment 0 is the kitchen itself)" if k == 0 else "")
            )
    for goal, anchor in problem.terms:
        if problem.query == anchor:
            raise ValueError(f"the query and the anchor are the same object ({anchor}); choose two")
        if not goal:
            raise ValueError(f"the goal is empty; give one or more of {', '.join(P.PREDICATES)}")
        for g in goal:
            if g not in P.INDEX:
                raise ValueError(f"unknown predicate {g!r}; choose from {', '.join(P.PREDICATES)}")
    pts = np.asarray(problem.points)
    mine = np.isin(labels, [k for _, k in roles])
    if not np.isfinite(pts[mine]).all():
        raise ValueError("the query's or the anchor's cloud holds NaN or infinite points")
    for role, k in roles:
        if (labels == k).sum() < C.MIN_VISIBLE_POINTS:
            raise ValueError(f"{role} {k} is not visible in the cloud (fewer than {C.MIN_VISIBLE_POINTS} points)")


def seen_for(problem: Problem) -> tuple:
    """The seen scene and the query's footprint (inner, ring) that the support check uses."""
    labels = np.asarray(problem.labels)
    seen = seen_scene.SeenScene.from_cloud(problem.points, labels, problem.query, problem.camera)
    cloud = torch.as_tensor(problem.points, dtype=torch.float32)[torch.as_tensor(labels) == problem.query]
    return seen, tuple(torch.as_tensor(f) for f in seen_scene.footprint(cloud.numpy()))
