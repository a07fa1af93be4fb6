"""An example command for a scene, checked before it is proposed: a first try that works.

    found = check_example(scene, physics, obs, seen, models, seed, stop)
    found.command, found.checked, found.why

The candidates are commands a student would type about the objects the robot named ("put the
red mug left of the blue box"), in a fixed order.  Each is carried out exactly as Execute will
carry it out (robot.arrangement.run_sequence: the same state, the same view, the same seed and
parts), on a kitchen of its own (worlds.lent); the first whose every goal holds is proposed as
checked.  Where none does within MAX_RUNS, none is proposed, and the answer says so.
"""

from dataclasses import dataclass

from ..language import CommandError, parse, steps_of
from ..planning import preset as make_preset
from ..planning.settings import DEFAULT_PRESET
from ..robot.arrangement import run_sequence
from . import worlds

RELATIONS = ("left of", "right of", "in front of", "behind", "near")  # our choice: the order tried
MAX_RUNS = 6  # our choice: candidates carried out before giving up (each plans, most also execute)
PRESET = DEFAULT_PRESET  # the planner's default parts, as the page's menu starts with them


@dataclass
class Example:
    command: str  # "" where none was found
    checked: bool  # every goal held when it was carried out on a copy of the scene
    why: str  # what happened, in words


def candidates(seen: list):
    """(query, command) about the named objects: each ordered pair, each relation; every object moved
    once before any is moved twice, every pair once before any pair twice."""
    n = len(seen)
    pairs = [(seen[q], seen[(q + d) % n]) for d in range(1, n) for q in range(n)]
    for r in range(len(RELATIONS)):
        for k, (q, a) in enumerate(pairs):
            yield q, f"put the {q.name} {RELATIONS[(k + r) % len(RELATIONS)]} the {a.name}"


def _halts(stop) -> dict:
    """run_sequence's callbacks that stop a check (InterruptedError) soon after `stop` is set."""

    def halt(*_):
        if stop is not None and stop():
            raise InterruptedError("the example's check was stopped")

    return {"on_plan": halt, "on_step": halt, "on_frame": halt}


def check_example(scene, physics, obs, seen, models, seed: int, stop=None) -> Example:
    """The first candidate whose every goal holds when carried out on `scene` at `physics`, seen as
    `obs` with the names `seen` (see the module's docstring); stop() ends the check early."""
    parts, tried = make_preset(PRESET, models.rel, models.disc("discriminator.pt")), []
    if len(seen) < 2:
        return Example("", False, "no example: the robot names fewer than two objects here; try New scene")
    ungraspable = set()  # objects the hand found no grasp of: no goal can help them
    for query, text in candidates(seen):
        if len(tried) >= MAX_RUNS or (stop is not None and stop()):
            break
        if query.segment in ungraspable:
            continue
        try:
            command = parse(text, seen)
        except CommandError:
            continue
        with worlds.lent(scene, physics) as (task, ik):
            out = run_sequence(task.world, steps_of(command), parts, ik, seed, obs, **_halts(stop))
        if out.success:
            return Example(text, True, "checked: planned, executed, and every goal held")
        step = out.steps[-1]
        if step.execution is not None and not step.execution.planned and not step.execution.no_placement:
            ungraspable.add(query.segment)
        tried.append(f"{text!r}: {step.reason}")
    return Example(
        "", False, f"no working example found ({len(tried)} tried; {tried[-1] if tried else ''}); try New scene"
    )
