"""The classroom's pages, drawn where the work runs: a scene, the plan's first iteration, the plan,
and an execution that opens where it ended.

Each page is a lesson-style page (viewer.page): the kitchen, the cloud the robot saw, a hidden
highlight layer per named object (the panel lights one up), the legend by the robot's names, then
the page's own steps.  An execution's last step is its end state: every object where it settled,
beside a ghost (a magenta wireframe) of each planned pose; its replay is the steps before it.
"""

import numpy as np

from ..viewer import Viewer, render, show_execution, show_plan
from ..viewer.drawing import above_floor, moves_of, show_end_state, show_iterations
from ..viewer.recording import OVERVIEW

HIGHLIGHT_SIZE = 0.012  # our choice: the pointed-at object's points, drawn this large
HIGHLIGHT_RGB = (1.0, 1.0, 0.2)


def _base(what: str, world, obs, seen) -> Viewer:
    v = Viewer(live=False, title=f"classroom: {what}")
    v.look_at()
    v.world(world, names={p.segment: p.name for p in seen})
    keep = above_floor(obs.points)
    v.cloud("cloud/scene", obs.points[keep], obs.labels[keep], 0.005, keep=True)
    for p in seen:
        pts = obs.points[obs.labels == p.segment]
        v.points(f"highlight/{p.segment}", pts, np.tile(HIGHLIGHT_RGB, (len(pts), 1)), HIGHLIGHT_SIZE, keep=True)
    return v


def _done(v: Viewer, what: str, message: str) -> str:
    return render(v.recording(), doc=f"Classroom: {what}\n\n{message}")


def listing(seen) -> str:
    return "the robot sees " + ", ".join(p.name for p in seen)


def scene_page(scene, world, obs, seen, message: str) -> str:
    v = _base("scene", world, obs, seen)
    v.step(f"{scene.words()}: {listing(seen)}")
    return _done(v, "scene", message)


def iteration_page(world, obs, seen, problem, iteration, message: str) -> str:
    """The plan's first CEM iteration, drawn as soon as it ends."""
    v = _base("plan", world, obs, seen)
    show_iterations(v, problem, [iteration], "plan/step1")
    return _done(v, "plan", message)


def _titled(k: int, command, names) -> str:
    """Step k of the command in words, its number said where the command has more than one."""
    said = command.steps[k - 1].sentence(names)
    return said if len(command.steps) == 1 else f"the command's step {k} of {len(command.steps)}: {said}"


def plan_page(world, obs, seen, command, plans, message: str) -> str:
    names = {p.segment: p.name for p in seen}
    v = _base("plan", world, obs, seen)
    for k, (problem, result) in enumerate(plans, start=1):
        v.step(_titled(k, command, names))
        show_plan(v, problem, result, name=f"plan/step{k}", world=world)
    return _done(v, "plan", message)


def execution_page(world, obs, seen, command, out, words: list, message: str) -> str:
    """Each executed step's replay, then the end state (see the module's docstring)."""
    names = {p.segment: p.name for p in seen}
    v = _base("execute", world, obs, seen)
    for k, s in enumerate(out.steps, start=1):
        v.step(_titled(k, command, names))
        if s.execution is not None:
            show_execution(v, world, s.execution)
    show_end_state(v, world, moves_of(out), words)
    return _done(v, "execute", message)


def stopped_page(world, obs, seen, frames: list, where: str) -> str:
    """A motion stopped by Cancel: its replay up to there, then the scene as the simulation left it."""
    v = _base("execute", world, obs, seen)
    if frames:
        v.step(f"the motion until it was {where.removeprefix('stopped ')}", OVERVIEW)
        v.animate_world(world, frames)
    v.step(f"{where}: the scene as the simulation left it", OVERVIEW)
    v.note(f"Execute was cancelled: {where}. The next command plans on the scene as it is now.")
    return _done(v, "execute", where)
