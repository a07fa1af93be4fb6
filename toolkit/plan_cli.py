"""`python -m toolkit plan`: plan a placement on a generated scene (by seed) or a saved one, print the
result, and write the viewer page with every iteration (samples coloured by cost, elites, final)."""
import json
import os

import numpy as np
import torch


def add_arguments(p):
    p.add_argument("--seed", type=int, default=0, help="scene seed (an evaluation scene with held-out objects)")
    p.add_argument("--scene", default=None, help="a saved scene .npz (from --save) instead of --seed")
    p.add_argument("--query", type=int, default=None, help="segment id of the object to move")
    p.add_argument("--anchor", type=int, default=None, help="segment id of the reference object")
    p.add_argument("--goal", default=None, help="comma-separated predicates, e.g. right_of or left_of,near")
    p.add_argument("--preset", default="full_lf100")
    p.add_argument("--checkpoints", default="checkpoints")
    p.add_argument("--discriminator", default=None,
                   help="another discriminator file (path or name in --checkpoints), e.g. discriminator_edge.pt")
    p.add_argument("--out", default="out/plan")
    p.add_argument("--save", default=None, help="save the sensed scene to this .npz")
    p.add_argument("--json", action="store_true")
    from .occlusion import NO_HIDE_HELP
    p.add_argument("--no-hide", action="store_true", help=NO_HIDE_HELP)
    p.add_argument("--execute", action="store_true", help="also move the object there in MuJoCo and judge")


def show_plan(viewer, problem, result, name="plan"):
    """Every iteration as a step: samples coloured by cost, the elites, then the final placement."""
    from .transform import place
    from .viewer import score_colors
    lab = problem.labels
    q = torch.as_tensor(problem.points[lab == problem.query], dtype=torch.float32)
    q = q[torch.randperm(len(q), generator=torch.Generator().manual_seed(0))[:48]]
    o_j = problem.points[lab == problem.anchor].mean(0)
    for s, it in enumerate(result.iterations):
        viewer.step(f"iteration {s}: {len(it.samples)} samples, {int(it.feasible.sum())} feasible, "
                    f"{len(it.elites)} elites")
        moved = place(q, o_j, it.samples).numpy()
        finite = np.isfinite(it.cost)
        good = np.zeros(len(it.cost))
        if finite.any():
            c = it.cost[finite]
            good[finite] = 1 - (c - c.min()) / max(c.max() - c.min(), 1e-9)
        colors = np.repeat(np.where(finite[:, None], score_colors(0.3 + 0.7 * good), [[0.35, 0.35, 0.35]]), len(q), 0)
        show = np.arange(len(moved))[:200]
        viewer.points(f"{name}/iter{s}/samples", moved[show].reshape(-1, 3), colors.reshape(len(moved), len(q), 3)[show].reshape(-1, 3), 0.006)
        if len(it.elites):
            e = moved[it.elites].reshape(-1, 3)
            viewer.points(f"{name}/iter{s}/elites", e, np.tile([1.0, 0.85, 0.0], (len(e), 1)), 0.011)
    viewer.step("final placement" if result.found else f"no placement: {result.reason}")
    if result.found:
        viewer.points(f"{name}/final", result.placed, np.tile([1.0, 0.9, 0.0], (len(result.placed), 1)), 0.012)


def main(a):
    from . import eval_planner as E, evaluate, parts
    from .planner import Problem, find_placement
    from .viewer import Viewer
    torch.set_num_threads(2)
    rel, disc = evaluate.load_models(a.checkpoints, a.discriminator)
    scene = None
    if a.scene:
        z = np.load(a.scene)
        from .sensing import Camera
        cam = Camera(z["cam_K"], z["cam_pos"], z["cam_R"], int(z["width"]), int(z["height"]))
        problem = Problem(z["points"], z["labels"], int(a.query or z["query"]), int(a.anchor or z["anchor"]),
                          tuple((a.goal or str(z["goal"])).split(",")), cam)
    else:
        scene = E.eval_scene(a.seed)
        problem = scene.problem
        problem.query = a.query or problem.query
        problem.anchor = a.anchor or problem.anchor
        problem.goal = tuple(a.goal.split(",")) if a.goal else problem.goal
        scene.query, scene.anchor, scene.goal = problem.query, problem.anchor, problem.goal
    if a.save:
        c = problem.camera
        np.savez_compressed(a.save, points=problem.points, labels=problem.labels, query=problem.query, anchor=problem.anchor,
                 goal=",".join(problem.goal), cam_K=c.K, cam_pos=c.pos, cam_R=c.R, width=c.width, height=c.height)
    result = find_placement(problem, parts.preset(a.preset, rel, disc), seed=a.seed)
    out = {"found": result.found, "reason": result.reason, "query": problem.query, "anchor": problem.anchor,
           "goal": list(problem.goal), "preset": a.preset, "seconds": round(result.seconds, 3),
           "delta": None if result.delta is None else [round(float(v), 4) for v in result.delta],
           "realism": round(result.realism, 3), "goal_prob": round(result.goal_prob, 3)}
    if a.execute and scene is not None and result.found:
        out.update({k: v for k, v in E.judge(scene, result, rel, disc).items() if k in ("successful", "stable", "moved")})
    v = Viewer(title=f"plan: {problem.goal} of {problem.query} relative to {problem.anchor}")
    v.look_at()
    if scene is not None:
        v.world(scene.world)
    keep = problem.points[:, 2] > -0.3
    v.cloud("cloud/scene", problem.points[keep], problem.labels[keep], 0.005, keep=True)
    show_plan(v, problem, result)
    page = v.save_html(os.path.join(a.out, "plan.html"))
    out["page"] = page
    if a.json:
        print(json.dumps(out))
    else:
        for k, val in out.items():
            print(f"{k}: {val}")
