"""A task: a sensed kitchen scene with a query, an anchor and a goal, as the evaluations pose it.

Scenes hold held-out objects (never seen in training) on the counter or in the open top drawer;
the query and the anchor are a random visible pair, neither stacked on the other, and the goal a
random direction from GOALS.  A task that names its query (Table 3) has that object seen and
standing free, carrying nothing and carried by nothing.  The same seed gives the same task.
"""

from dataclasses import dataclass

import numpy as np

from .. import config as C
from . import object_sets, seeds
from . import predicates as P
from . import scene as W
from .scene import World
from .sensing import Observation, Sensor

GOALS = ("in_front_of", "behind", "left_of", "right_of")
GOAL_SPOT = 0.15  # our choice: a reachable task asks only for directions whose spot 15 cm from the anchor
# is on the counter and within REACH (the paper's operator chose commands by prompt)
QUERY_DRAWS = 10  # our choice: a named query hidden or in a stack redraws the layout, up to 10 times


@dataclass
class Task:
    world: World
    obs: Observation
    query: int  # segment id of the object to move
    anchor: int  # segment id of the reference object
    goal: tuple  # predicate names that must hold, e.g. ("right_of",)
    seed: int

    @property
    def names(self) -> list:
        """The simulator's object names, by segment id - 1 (for grading and narration, not for planning)."""
        return [o.name for o in self.world.spec.objects]


def reachable_goals(anchor_centroid) -> tuple:
    """The directions whose target spot (GOAL_SPOT from the anchor's centroid) lies on the counter
    and within the arm's reach, as an operator watching the scene would only ask for those."""
    out = []
    for name, step in zip(GOALS, ((-1, 0), (1, 0), (0, 1), (0, -1))):
        x, y = anchor_centroid[0] + GOAL_SPOT * step[0], anchor_centroid[1] + GOAL_SPOT * step[1]
        on_counter = C.COUNTER_X[0] < x < C.COUNTER_X[1] and C.COUNTER_Y[0] < y < C.COUNTER_Y[1]
        if on_counter and np.hypot(x, y) < C.REACH:
            out.append(name)
    return tuple(out) or GOALS


def _candidates(world, pairs, supports, carried, query_name, seed) -> list:
    """The (query, anchor) pairs a task may draw: seen, the query carrying nothing and the anchor
    resting on nothing (any seen pair where none is); with query_name, the pairs of that object."""
    cands = [(i, j) for i, j in pairs if i not in supports and j not in carried] or pairs
    takeable = [(i, j) for i, j in cands if object_sets.can_be_query(world.spec.objects[i - 1])]
    cands = takeable or cands
    if not cands:
        raise RuntimeError(f"eval scene {seed}: fewer than two visible objects")
    if query_name:
        named = lambda ps: [(i, j) for i, j in ps if world.spec.objects[i - 1].name == query_name]  # noqa: E731
        cands = named(cands) or named(pairs)
        if not cands:
            raise RuntimeError(f"eval scene {seed}: the {query_name} is not visible")
    return cands


def make_task(
    seed: int,
    big_box: bool = False,
    query_name: str | None = None,
    drawer_open: bool | None = None,
    reachable: bool = False,
    layout: str = C.LAYOUT,
    object_set: str = C.OBJECT_SET,
    redraw: int = 0,
) -> Task:
    """A held-out-object kitchen scene with a query, an anchor and a goal (same seed, same task).
    With query_name, that object is the query (Table 3) and the drawer is closed unless asked.
    With reachable, the goal is drawn only among the directions the arm can reach (Table 3).
    object_set: the novel objects the kitchen is made of ("procedural" or "ycb", object_sets.py).
    redraw: the same task in its redraw-th further layout (a user's object hidden where the query
    stood, user_object.task_with)."""
    rng = seeds.rng("task", seed)
    n = int(rng.integers(C.MIN_OBJECTS, C.MAX_OBJECTS + 1))
    pool = object_sets.task_objects(object_set)
    names = tuple(rng.choice(pool, n, replace=False))
    if query_name:
        others = [x for x in pool if x != query_name]
        names = (query_name,) + tuple(rng.choice(others, min(n, 4) - 1, replace=False))
        drawer_open = False if drawer_open is None else drawer_open
    first = redraw * QUERY_DRAWS
    for attempt in range(first, first + (QUERY_DRAWS if query_name else 1)):
        world = W.random_world(
            seeds.task_world(seed, attempt),
            held_out=names,
            big_box=big_box,
            n_objects=len(names),
            drawer_open=drawer_open,
            layout=layout,
        )
        with Sensor(world) as s:
            obs = s.observe(noise=True, rng=seeds.rng("view noise", seed))
        pairs = P.visible_pairs(obs.labels, world.n_objects)
        gt = P.ground_truth(world, pairs)
        supports = {j for (i, j), row in zip(pairs, gt) if row[P.INDEX["above"]]}
        carried = {i for (i, j), row in zip(pairs, gt) if row[P.INDEX["above"]]}
        named = {i for i, _ in pairs if query_name and world.spec.objects[i - 1].name == query_name}
        if not query_name or named - supports - carried:  # the named query seen and standing free
            break
    cands = _candidates(world, pairs, supports, carried, query_name, seed)
    i, j = cands[rng.integers(len(cands))]
    goals = reachable_goals(obs.points[obs.labels == j].mean(0)) if reachable else GOALS
    goal = (goals[rng.integers(len(goals))],)
    return Task(world, obs, int(i), int(j), goal, seed)
