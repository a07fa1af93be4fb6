"""The classroom's pages, drawn where the work runs: a scene, the plan's first iteration, the plan,
and an execution that opens where it ended.

Each page is a lesson-style page (viewer.page): the kitchen, the cloud the robot saw, a hidden
highlight layer per named object (the panel lights one up), the legend by the robot's names, then
the page's own steps.  An execution's last step is its end state: every object where it settled,
beside a ghost (a magenta wireframe) of each planned pose; its replay is the steps before it.
"""

import mujoco
import numpy as np

from ..viewer import Viewer, render, show_execution, show_plan
from ..viewer.drawing import FINAL_RGB, above_floor, placed_mesh, show_iterations
from ..viewer.recording import OVERVIEW, framing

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


def plan_page(world, obs, seen, command, plans, message: str) -> str:
    names = {p.segment: p.name for p in seen}
    v = _base("plan", world, obs, seen)
    for k, (problem, result) in enumerate(plans, start=1):
        v.step(f"step {k} of {len(command.steps)}: {command.steps[k - 1].sentence(names)}")
        show_plan(v, problem, result, name=f"plan/step{k}", world=world)
    return _done(v, "plan", message)


def execution_page(world, obs, seen, command, out, words: list, message: str) -> str:
    """Each executed step's replay, then the end state (see the module's docstring)."""
    names = {p.segment: p.name for p in seen}
    v = _base("execute", world, obs, seen)
    for k, s in enumerate(out.steps, start=1):
        v.step(f"step {k}: {command.steps[k - 1].sentence(names)}")
        if s.execution is not None:
            show_execution(v, world, s.execution)
    end_state(v, world, out, words)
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


def _ghost(v: Viewer, name: str, world, query: int, ex, plan) -> None:
    """The planned pose's wireframe: the query's mesh where it stood before the pick (the execution's
    first frame), moved by M(delta)."""
    saved = world.data.qpos.copy()
    world.data.qpos[:] = ex.frames[0]
    mujoco.mj_kinematics(world.model, world.data)
    placed_mesh(v, name, world, query, ex.delta, plan.query_centroid, plan.o_j)
    world.data.qpos[:] = saved
    mujoco.mj_forward(world.model, world.data)


def end_state(v: Viewer, world, out, words: list) -> None:
    """The last step: the objects where they settled and a ghost of each executed step's planned pose,
    framed on the moved objects and their anchors, the outcome in words as its narration."""
    around = []
    for k, s in enumerate(out.steps, start=1):
        ex, plan = s.execution, s.plan
        if ex is None or ex.delta is None or plan is None:
            continue
        _ghost(v, f"ghost/step{k}", world, s.query, ex, plan)
        around += [world.object_vertices(s.query), world.object_vertices(s.terms[0][1])]
    v.step("where it ended: " + words[-1], framing(np.concatenate(around)) if around else None)
    for layer in [n for n in v.layers if n.startswith("ghost/")]:
        v.layers[layer] = len(v.steps) - 1
    v.mark("planned pose (ghost)", FINAL_RGB, "wire")
    for line in words:
        v.note(line)
