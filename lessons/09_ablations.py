"""Lesson 09: ablations (Table 1's rows) side by side.

The same scenes under each preset: the full model (lambda_f = 100 and 1), no
discriminator, the prior's mean only, and the MDN density as the realism score.
In the paper, without the discriminator the planner finds poses the relational classifier
likes that are not physically realistic (3 of 100 successful).  Here p_rho has learned that
a directional relation asks for the same surface, so most of those poses still stand
(`eval table1`: 84 of 100); the rows part on f's judgement ("found realistic": 82 with the
discriminator, 54 without).  Look at where they land.  A last row (ours)
plans with the full model and the discriminator trained with edge negatives too
(`discriminator_edge.pt`); every row is judged by the shipped discriminator.
"""

# %% setup
import numpy as np

from toolkit.eval.judge import judge
from toolkit.models import load_models
from toolkit.planning import Problem, find_placement, parts
from toolkit.viewer import Lesson
from toolkit.world.tasks import make_task

with Lesson("09_ablations", __doc__) as L:
    rel, disc = load_models()
    _, disc_edge = load_models(discriminator="discriminator_edge.pt")
    n = 2 if L.quick else 10
    presets = {p: parts.preset(p, rel, disc) for p in parts.PRESETS}
    presets["full_lf100_edge_f"] = parts.preset("full_lf100", rel, disc_edge)
    rows = {p: [] for p in presets}
    for s in range(n):
        scene = make_task(20_000 + L.args.seed * 100 + s)
        if s == 0:
            L.viewer.world(scene.world)
        for p, preset in presets.items():
            res = find_placement(Problem.of(scene), preset, seed=s)
            j = judge(scene, res, rel, disc)
            rows[p].append(j)
            if s == 0 and res.found:
                # %% where each preset puts the object in the first scene
                L.viewer.step(f"{p}: f {j['realism']:.2f}, moved {100 * j['moved']:.1f} cm, success {j['successful']}")
                L.viewer.points(f"ablation/{p}", res.placed, np.tile([1.0, 0.8, 0.0], (len(res.placed), 1)), 0.012)
    L.say(f"{'preset':18s} found_pred  realistic  success  stable   (of {n} scenes)")
    for p in presets:
        m = {
            k: np.mean([r[k] for r in rows[p]]) for k in ("found_predicates", "found_realistic", "successful", "stable")
        }
        L.say(
            f"{p:18s} {m['found_predicates']:9.2f} {m['found_realistic']:10.2f} "
            f"{m['successful']:8.2f} {m['stable']:7.2f}"
        )
        L.figure(f"{p} success", float(m["successful"]))
