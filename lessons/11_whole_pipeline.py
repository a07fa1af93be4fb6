"""Lesson 11: the whole pipeline on a new scene, with the goal from the command line.

    python lessons/11_whole_pipeline.py --goal left_of --seed 3
sense -> plan -> grasp -> move -> place -> measure, each a step in the viewer.
"""
# %% setup
from toolkit import eval_planner as E, evaluate
from toolkit.ik import IK
from toolkit.lesson import Lesson
from toolkit.pipeline import run


def extra(ap):
    ap.add_argument("--goal", default="in_front_of", help="comma-separated predicates")


with Lesson("11_whole_pipeline", __doc__, extra=extra) as L:
    rel, disc = evaluate.load_models()
    scene = E.eval_scene(30_000 + L.args.seed)
    scene.goal = tuple(L.args.goal.split(","))
    L.viewer.world(scene.world)
    names = [o.name for o in scene.world.spec.objects]
    L.say(f"task: put the {names[scene.query - 1]} {L.args.goal} the {names[scene.anchor - 1]}")
    # %% run it
    out = run(scene, rel, disc, IK(), viewer=L.viewer, seed=L.args.seed)
    L.say(f"outcome: {out.reason}")
    L.figure("planned", out.planned)
    L.figure("grasped", out.grasped)
    L.figure("placed", out.placed)
    L.figure("pipeline seconds", out.seconds)
