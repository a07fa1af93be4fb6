"""Drawing the toolkit's data in a Viewer: the sensed cloud, the planner's iterations, the arm's motion,
and where a motion left the objects beside the poses they were planned for.

Every function takes a Viewer and what a chapter returned; nothing here changes that data.
"""

import mujoco
import numpy as np
import torch

from .. import config as C
from ..world.transform import motion, place
from .colours import score_colors
from .recording import OVERVIEW, framing


def above_floor(points) -> np.ndarray:
    """The points above FLOOR_CUT (the floor seen past the counter is left out of drawings)."""
    return np.asarray(points)[:, 2] > C.FLOOR_CUT


SAMPLE_SIZE, ELITE_SIZE, FINAL_SIZE = 0.014, 0.006, 0.01  # our choice: point sizes (m) of the planner's layers
ELITE_RGB = (0.15, 0.35, 1.0)  # blue: not on the cost scale (red -> green) nor grey
FINAL_RGB = (1.0, 0.0, 1.0)  # magenta, drawn as a wireframe where the mesh is known
REJECTED_RGB = (0.35, 0.35, 0.35)


def show_sensed(viewer, problem, name: str = "pipeline/cloud") -> None:
    """A step with the segmented cloud the planner sees."""
    keep = above_floor(problem.points)
    viewer.step(
        f"sensed: the segmented cloud the planner sees; goal {', '.join(problem.goal)}"
        f" (query {problem.query}, anchor {problem.anchor})"
    )
    viewer.cloud(name, problem.points[keep], problem.labels[keep], 0.005)


def plan_legend(viewer) -> None:
    """The planner's layers in the legend: samples by cost, rejected ones, elites, the final placement."""
    viewer.mark("sample (its centroid), by cost", "#e61a1a|#1ae61a|high cost,low cost", "bar")
    viewer.mark("rejected sample (Eqs. 3-5 fail)", REJECTED_RGB, "points")
    viewer.mark("elite: the query placed there", ELITE_RGB, "points")
    viewer.mark("final placement", FINAL_RGB, "wire")


def show_plan(viewer, problem, result, name: str = "plan", world=None) -> None:
    """Every iteration as a step: each sample's centroid coloured by its cost (grey: rejected), the
    elites as the query's cloud placed there, then the final placement (a wireframe of the query's
    mesh when `world` is given). The view frames the anchor and the samples."""
    show_iterations(viewer, problem, result.iterations, name)
    show_final(viewer, problem, result, name, world)


def show_final(viewer, problem, result, name: str = "plan", world=None) -> None:
    """A step with the plan's final placement (its query's cloud, and its mesh's wireframe when
    `world` is given), or with why there is none."""
    lab = problem.labels
    if not result.found:
        viewer.step(f"no placement: {result.reason}")
        return
    viewer.step(
        f"final placement: f {result.realism:.2f}, goal probability {result.goal_prob:.2f}",
        framing(np.r_[problem.points[lab == problem.anchor], result.placed]),
    )
    viewer.points(f"{name}/final", result.placed, np.tile(FINAL_RGB, (len(result.placed), 1)), FINAL_SIZE)
    if world is not None:
        placed_mesh(viewer, f"{name}/final_mesh", world, problem.query, result.delta, result.query_centroid, result.o_j)


def show_iterations(viewer, problem, iterations: list, name: str = "plan", first: int = 0) -> None:
    """A step per CEM iteration (numbered from `first`): the samples' centroids coloured by cost
    (grey: rejected) and the elites as the query's cloud placed there."""
    lab = problem.labels
    q = torch.as_tensor(problem.points[lab == problem.query], dtype=torch.float32)
    q = q[torch.randperm(len(q), generator=torch.Generator().manual_seed(0))[:48]]
    o_j = problem.points[lab == problem.anchor].mean(0)
    plan_legend(viewer)
    for s, it in enumerate(iterations, start=first):
        centres = o_j + it.samples[:, :3]
        camera = framing(np.r_[problem.points[lab == problem.anchor], centres]) if s == first else None
        viewer.step(
            f"iteration {s}: {len(it.samples)} samples, {int(it.feasible.sum())} feasible, {len(it.elites)} elites",
            camera,
        )
        finite = np.isfinite(it.cost)
        good = np.zeros(len(it.cost))
        if finite.any():
            c = it.cost[finite]
            good[finite] = 1 - (c - c.min()) / max(c.max() - c.min(), 1e-9)
        colors = np.where(finite[:, None], score_colors(good), [REJECTED_RGB])
        viewer.points(f"{name}/iter{s}/samples", centres, colors, SAMPLE_SIZE)
        if len(it.elites):
            e = place(q, o_j, it.samples[it.elites]).numpy().reshape(-1, 3)
            viewer.points(f"{name}/iter{s}/elites", e, np.tile(ELITE_RGB, (len(e), 1)), ELITE_SIZE)


def placed_mesh(viewer, name: str, world, query: int, delta, o_i, o_j, rgb=FINAL_RGB) -> None:
    """The query's exact mesh moved by M(delta), as a wireframe."""
    from meshcat import geometry as g

    M = motion(delta, o_i, o_j)
    v = world.object_vertices(query) @ M[:3, :3].T + M[:3, 3]
    faces = world.spec.objects[query - 1].mesh.faces
    color = int(rgb[0] * 255) << 16 | int(rgb[1] * 255) << 8 | int(rgb[2] * 255)
    viewer.set_object(name, g.TriangularMeshGeometry(v, faces), g.MeshBasicMaterial(color=color, wireframe=True))


def show_execution(viewer, world, ex, name: str = "world") -> None:
    """A step with the arm's recorded motion (in simulated time), and which placement it used."""
    if not ex.frames:
        return
    fallback = (
        ""
        if ex.rank == 0 and not ex.turn
        else (
            f"; the best placement was out of reach or blocked for the hand or arm, the planner's #{ex.rank + 1} used"
            + (f", turned {np.degrees(ex.turn):+.0f} degrees" if ex.turn else "")
        )
    )
    viewer.step(f"pick and place ({ex.grasp.kind} grasp): {ex.reason}{fallback}", OVERVIEW)
    viewer.animate_world(world, ex.frames, name)


def _ghost(v, name: str, world, query: int, ex, plan) -> None:
    """The planned pose's wireframe: the query's mesh where it stood before the pick (the execution's
    first frame), moved by M(delta)."""
    saved = world.data.qpos.copy()
    world.data.qpos[:] = ex.frames[0]
    mujoco.mj_kinematics(world.model, world.data)
    placed_mesh(v, name, world, query, ex.delta, plan.query_centroid, plan.o_j)
    world.data.qpos[:] = saved
    mujoco.mj_forward(world.model, world.data)


def moves_of(out) -> list:
    """(query, anchor, execution, plan) of each step of a robot.arrangement SequenceOutcome."""
    return [(s.query, s.terms[0][1], s.execution, s.plan) for s in out.steps]


def show_end_state(v, world, moves: list, words: list) -> None:
    """The last step: the objects where they settled and a ghost of each move's planned pose (moves:
    (query, anchor, execution, plan) each, moves_of), framed on the moved objects and their anchors,
    the outcome in words as its narration."""
    around = []
    for k, (query, anchor, ex, plan) in enumerate(moves, start=1):
        if ex is None or ex.delta is None or plan is None or not ex.frames:
            continue
        _ghost(v, f"ghost/step{k}", world, query, ex, plan)
        around += [world.object_vertices(query), world.object_vertices(anchor)]
    v.step("where it ended: " + words[-1], framing(np.concatenate(around)) if around else None)
    for layer in [n for n in v.layers if n.startswith("ghost/")]:
        v.layers[layer] = len(v.steps) - 1
    v.mark("planned pose (ghost)", FINAL_RGB, "wire")
    for line in words:
        v.note(line)
