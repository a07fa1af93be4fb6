"""Lesson 11: the whole pipeline on a new task, with the goal from the command line.

    python lessons/11_whole_pipeline.py --goal left_of --seed 3

Everything the lessons before built, end to end: sense the kitchen (lesson 02), plan a
placement the arm can reach and the seen scene holds up (lessons 05-08; planned again where the
arm can reach none of it, `robot.run`), grasp, carry and place the object with the Panda (lesson
10), and measure the outcome by physics and the ground-truth rules.  Each stage is a step; the
one before last replays the arm in simulated time (use the speed control to slow it down), and
the last shows where the object settled beside a ghost of its planned pose, the outcome in words.
"""

# %% setup: a task the training data never saw
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import DEFAULT_PRESET, parts
from toolkit.robot import IK, run_task
from toolkit.viewer import show_execution, show_plan, show_sensed
from toolkit.viewer.drawing import show_end_state
from toolkit.world import seeds
from toolkit.world.predicates import outcome_text
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--goal", default="in_front_of", help="comma-separated predicates")


TRY_THIS = (
    "--goal behind",
    "Behind the anchor is farther from the robot: the planner keeps placements within "
    "72 cm of its base, the arm carries the object higher over the anchor, and a tall anchor can leave no "
    "reachable placement (the outcome then says why).",
)

with Lesson("11_whole_pipeline", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    task = make_task(seeds.LESSON11_TASKS + L.args.seed, object_set=L.args.objects)
    task.goal = tuple(L.args.goal.split(","))
    names = {k: n.replace("_", " ") for k, n in enumerate(task.names, start=1)}
    L.viewer.world(task.world)
    L.viewer.task(names, task.query, task.anchor, task.goal)
    print(f"task: {L.viewer.goal}")  # the page shows it at its top

    # %% sense, plan for the arm, pick and place, then measure
    # The planner's problem asks for placements within the arm's reach (config.REACH) and held up
    # by what the camera saw (planning/seen_scene.py); its result carries the ranked placements,
    # the seen scene and the query's footprint, which execution uses as they are.  The arm tries
    # the placements in robot/placements.py's order, with a grasp it can reach; where it can reach
    # none, the pipeline plans again with fresh draws (robot/pipeline.py, at most REPLANS times).
    # The outcome is judged after the object settles: the goal by the ground-truth rules, and
    # whether it ended within 5 cm of where the plan put it.
    def draw(problem, plan, k):
        if k == 0:
            show_sensed(L.viewer, problem)
        else:
            L.say(f"plan {k} gave the arm nothing to execute: planning again with fresh draws (plan {k + 1})")
        show_plan(L.viewer, problem, plan, name=f"pipeline/plan{'' if k == 0 else k + 1}", world=task.world)

    out = run_task(task, parts.preset(DEFAULT_PRESET, rel, disc), IK(), seed=L.args.seed, on_plan=draw)
    if out.execution is not None:
        show_execution(L.viewer, task.world, out.execution)

    # %% where it ended
    # The last step is the end state: the object where it settled (the replay's last frame), a
    # magenta wireframe where the plan put it, and the outcome in words.
    verdict = "placed: the goal holds and it stands where planned" if out.placed else f"not placed: {out.reason}"
    ex = out.execution
    settled = "it was not moved" if ex is None or not out.grasped else outcome_text(ex.goal_holds, ex.moved)
    words = [f"{L.viewer.goal}: {settled}", verdict]
    show_end_state(L.viewer, task.world, [(task.query, task.anchor, out.execution, out.plan)], words)
    L.figure("placed", out.placed)
    L.figure("planned", out.planned)
    L.figure("grasped", out.grasped)
    L.figure("pipeline seconds", out.seconds)
    L.figure("plans made", out.plans)
