"""Lesson 11: the whole pipeline on a new scene, with the goal from the command line.

    python lessons/11_whole_pipeline.py --goal left_of --seed 3
sense -> plan -> grasp -> move -> place -> measure, each a step in the viewer.
"""

# %% setup
from toolkit.models import load_models
from toolkit.planning import parts
from toolkit.robot import IK, execute_plan, plan_for_arm
from toolkit.viewer import Lesson, show_execution, show_plan, show_sensed
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--goal", default="in_front_of", help="comma-separated predicates")


with Lesson("11_whole_pipeline", __doc__, extra=extra) as L:
    rel, disc = load_models()
    scene = make_task(30_000 + L.args.seed)
    scene.goal = tuple(L.args.goal.split(","))
    L.viewer.world(scene.world)
    names = [o.name for o in scene.world.spec.objects]
    L.say(f"task: put the {names[scene.query - 1]} {L.args.goal} the {names[scene.anchor - 1]}")
    # %% run it
    problem, plan = plan_for_arm(scene, parts.preset("full_lf100", rel, disc), seed=L.args.seed)
    show_sensed(L.viewer, problem)
    show_plan(L.viewer, problem, plan, name="pipeline/plan")
    out = execute_plan(scene, problem, plan, IK(), plan.seconds)
    if out.execution is not None:
        show_execution(L.viewer, scene.world, out.execution)
    L.say(f"outcome: {out.reason}")
    L.figure("planned", out.planned)
    L.figure("grasped", out.grasped)
    L.figure("placed", out.placed)
    L.figure("pipeline seconds", out.seconds)
