"""`python -m toolkit demo`: the whole pipeline on a kitchen scene, shown step by step.

Sense the scene (segmented RGB-D cloud), pick a query, an anchor and a goal, plan the
placement (Algorithm 1), grasp, move and place with the Panda in MuJoCo, and measure
the outcome by physics.  The page (always) goes into --out; --step waits between steps
in the live viewer; --json prints {"planned", "grasped", "placed"}.
"""
import json
import os
import time

import torch


def main(a):
    from . import eval_planner as E, evaluate
    from .ik import IK
    from .pipeline import run
    from .viewer import Viewer
    torch.set_num_threads(2)
    t0 = time.time()
    os.makedirs(a.out, exist_ok=True)
    rel, disc = evaluate.load_models(getattr(a, "checkpoints", "checkpoints"))
    scene = E.eval_scene(a.seed, reachable=not getattr(a, "goal", None))
    if getattr(a, "goal", None):
        scene.goal = tuple(a.goal.split(","))
    with Viewer(live=not a.headless, port=a.port, step=a.step, title="semantic placement demo") as v:
        v.look_at()
        v.world(scene.world)
        names = [o.name for o in scene.world.spec.objects]
        q, an = names[scene.query - 1], names[scene.anchor - 1]
        print(f"task: put the {q} (segment {scene.query}) {' and '.join(scene.goal)} the {an} (segment {scene.anchor})")
        out = run(scene, rel, disc, IK(), viewer=v, seed=a.seed)
        v.step(f"outcome: planned {out.planned}, grasped {out.grasped}, placed {out.placed}")
        v.world(scene.world, "final", keep=False)
        page = v.save_html(os.path.join(a.out, "demo.html"))
    result = {"planned": out.planned, "grasped": out.grasped, "placed": out.placed}
    if a.json:
        print(json.dumps(result))
    else:
        print(f"planned: {out.planned}, grasped: {out.grasped}, placed: {out.placed} ({out.reason})")
        print(f"page: {page}")
        print(f"demo took {time.time() - t0:.1f} s")
