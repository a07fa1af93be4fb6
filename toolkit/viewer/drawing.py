"""Drawing the toolkit's data in a Viewer: the sensed cloud, the planner's iterations, the arm's motion.

Every function takes a Viewer and what a chapter returned; nothing here changes that data.
"""

import numpy as np
import torch

from .. import config as C
from ..world.transform import place
from .meshcat_viewer import score_colors


def above_floor(points):
    """The points above FLOOR_CUT (the floor seen past the counter is left out of drawings)."""
    return np.asarray(points)[:, 2] > C.FLOOR_CUT


def show_sensed(viewer, problem, name="pipeline/cloud"):
    """A step with the segmented cloud the planner sees."""
    keep = above_floor(problem.points)
    viewer.step(
        f"sensed: segmented cloud; goal {', '.join(problem.goal)}(query {problem.query}, anchor {problem.anchor})"
    )
    viewer.cloud(name, problem.points[keep], problem.labels[keep], 0.005)


def show_plan(viewer, problem, result, name="plan"):
    """Every iteration as a step: samples coloured by cost, the elites, then the final placement."""
    lab = problem.labels
    q = torch.as_tensor(problem.points[lab == problem.query], dtype=torch.float32)
    q = q[torch.randperm(len(q), generator=torch.Generator().manual_seed(0))[:48]]
    o_j = problem.points[lab == problem.anchor].mean(0)
    for s, it in enumerate(result.iterations):
        viewer.step(
            f"iteration {s}: {len(it.samples)} samples, {int(it.feasible.sum())} feasible, {len(it.elites)} elites"
        )
        moved = place(q, o_j, it.samples).numpy()
        finite = np.isfinite(it.cost)
        good = np.zeros(len(it.cost))
        if finite.any():
            c = it.cost[finite]
            good[finite] = 1 - (c - c.min()) / max(c.max() - c.min(), 1e-9)
        colors = np.repeat(np.where(finite[:, None], score_colors(0.3 + 0.7 * good), [[0.35, 0.35, 0.35]]), len(q), 0)
        show = np.arange(len(moved))[:200]
        viewer.points(
            f"{name}/iter{s}/samples",
            moved[show].reshape(-1, 3),
            colors.reshape(len(moved), len(q), 3)[show].reshape(-1, 3),
            0.006,
        )
        if len(it.elites):
            e = moved[it.elites].reshape(-1, 3)
            viewer.points(f"{name}/iter{s}/elites", e, np.tile([1.0, 0.85, 0.0], (len(e), 1)), 0.011)
    viewer.step("final placement" if result.found else f"no placement: {result.reason}")
    if result.found:
        viewer.points(f"{name}/final", result.placed, np.tile([1.0, 0.9, 0.0], (len(result.placed), 1)), 0.012)


def show_execution(viewer, world, ex, name="world"):
    """A step with the arm's recorded motion, and which placement it used."""
    if not ex.frames:
        return
    fallback = (
        ""
        if ex.rank == 0 and not ex.turn
        else f"; the best placement was out of reach or blocked for the hand or arm, the planner's #{ex.rank + 1} used"
        + (f", turned {np.degrees(ex.turn):+.0f} degrees" if ex.turn else "")
    )
    viewer.step(f"pick and place ({ex.grasp.kind} grasp): {ex.reason}{fallback}")
    viewer.animate_world(world, ex.frames, name)
