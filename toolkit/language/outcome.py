"""What an executed command did, in plain words, with the names the robot gave the objects.

    lines = outcome_words(out, command, names)   # one line a step, then the verdict

A step's line says whether the object was moved, whether its goal holds after settling, how far
(in cm) it came to rest from its planned pose and whether it is stable (moved less than
STABLE_DIST), e.g. "the red box was placed right of the blue cylinder: the goal holds;
it came to rest 0.5 cm from its planned pose (stable)".
"""

from .. import config as C
from .command import SAID


def terms_words(terms, names: dict) -> str:
    """[(goal, anchor), ...] in words: "right of the blue cylinder and near the mug"."""
    return " and ".join(" and ".join(SAID[p] for p in g) + f" the {names[a]}" for g, a in terms)


def step_words(query: int, terms, step, names: dict) -> str:
    """One step, in words (see the module's docstring): moving `query` to its terms, and how it did
    (robot.pipeline's Outcome, of a task or of a step)."""
    q, where = names[query], terms_words(terms, names)
    ex = step.execution
    if ex is None:
        return f"the {q} was not moved: no pose was found {where} ({step.reason.removeprefix('planner: ')})"
    if not step.planned:
        return f"the {q} was not moved: the arm cannot carry the plan out ({step.reason.removeprefix('motion: ')})"
    if not step.grasped:
        return f"the {q} was not moved: the fingers closed on it but did not lift it"
    holds = "the goal holds" if ex.goal_holds else "the goal does not hold"
    cm = 100 * float(ex.moved)
    stable = "stable" if ex.moved < C.STABLE_DIST else f"not stable: more than {100 * C.STABLE_DIST:.0f} cm"
    return f"the {q} was put {where}: {holds}; it came to rest {cm:.1f} cm from its planned pose ({stable})"


def verdict(out) -> str:
    """The command's outcome in one sentence."""
    if out.success:
        return "Every goal holds."
    if out.steps and all(s.placed for s in out.steps) and out.holds_at_end:
        undone = [k for k, h in enumerate(out.holds_at_end, start=1) if not h]
        return f"Not every goal holds: a later step undid step {', '.join(map(str, undone))}."
    return "Not every goal holds."


def outcome_words(out, names: dict) -> list:
    """A line a step done (see the module's docstring; "step k: " where there are several), then
    the verdict."""
    lines = [step_words(s.query, s.terms, s, names) for s in out.steps]
    if len(lines) > 1:
        lines = [f"step {k}: {line}" for k, line in enumerate(lines, start=1)]
    return lines + [verdict(out)]
