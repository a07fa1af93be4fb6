"""Lesson 12: commands in words, objects named by what the robot sees, goals over two anchors,
and arrangements in sequence.

    python lessons/12_commands_in_words.py --command "put the red mug left of the yellow box"

The paper plans one query against one anchor given by segment ids.  Here the robot names every
segment itself: a category from the object's cloud (a small classifier on the encoder's
embedding e(x), `train classifier`) and a colour from its pixels in the RGB image.  A command in
words is parsed offline by a small grammar into steps of (query, [(predicate, anchor), ...]);
a step with two anchors is one planning problem whose cost and constraints take every term; and
the steps are carried out one after another by the Panda, the scene sensed again before each.
"""

# %% setup: a kitchen of novel objects (YCB scans; --objects procedural: our shapes)
import numpy as np

from toolkit.eval.judge import teleport_and_settle
from toolkit.language import CommandError, parse, perceive, problem_for, steps_of
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.models.classifier import load_classifier
from toolkit.planning import DEFAULT_PRESET, find_placement, parts
from toolkit.robot import IK
from toolkit.robot.arrangement import run_sequence
from toolkit.viewer import show_execution, show_plan
from toolkit.world import seeds
from toolkit.world.predicates import outcome_text
from toolkit.world.sensing import Sensor
from toolkit.world.tasks import make_task


def extra(ap):
    ap.add_argument("--command", default=None, help="a command in words (default: one made from the names seen)")


TRY_THIS = (
    '--command "put the cookie box near the mug"',
    "A word the robot does not perceive: 'cookie' names no colour, category or place, so the parse stops"
    " with a message that lists the objects it sees.",
)


def default_command(seen):
    """Two steps over the objects seen: the first with two anchors, the second placing another object."""
    a, b, c, *rest = seen
    second = f", then put the {rest[0].name} behind the {a.name}" if rest else ""
    return f"put the {a.name} in front of the {b.name} and near the {c.name}{second}"


with Lesson("12_commands_in_words", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    _, clf = load_classifier()
    for s in range(50):
        task = make_task(seeds.LESSON12_TASKS + L.args.seed * 50 + s, object_set=L.args.objects)
        if task.world.n_objects >= 4:
            break

    # %% names from what the camera saw
    # The category is the classifier's answer on the segment's cloud; the colour is the mean of
    # the segment's pixels in the RGB image, named by hue.  Two segments with one name get a word
    # that tells them apart (tall/short, or left/middle/right as the robot sees them).  The
    # simulator's object names appear only in the last column, to grade.
    with Sensor(task.world) as sensor:
        obs = sensor.observe(rgb=True, noise=True, rng=np.random.default_rng([task.seed, 1]))
    seen = perceive(obs, rel, clf)
    names = {p.segment: p.name for p in seen}
    L.table(
        "What the robot calls each object",
        ["segment", "name", "category p", "mean colour", "simulator's name"],
        [
            [
                p.segment,
                p.name,
                f"{p.confidence:.2f}",
                "#" + "".join(f"{int(255 * c):02x}" for c in p.rgb),
                task.names[p.segment - 1],
            ]
            for p in seen
        ],
    )
    L.viewer.world(task.world, names=names)  # the legend says the robot's names, not the simulator's
    L.viewer.step("the objects, named by what the camera saw: " + ", ".join(names.values()))
    L.viewer.cloud("named/cloud", obs.points, obs.labels, 0.005)

    # %% parse a command
    # The grammar: [verb] object relation object [and relation object]... [then ...].  Each
    # object phrase must name exactly one object seen; a word outside the vocabulary, an object
    # that is not there, or a phrase that fits two objects stops the parse with a message.
    text = L.args.command or default_command(seen)
    L.say(f'command: "{text}"')
    try:
        command = parse(text, seen)
    except CommandError as e:
        L.say(f"the parse stops: {e}")
        L.figure("parsed", False)
        command = None
    if command is not None:
        L.table(
            "The parse, step by step",
            ["step", "(query, [(predicate, anchor), ...])"],
            [[k, s.describe(names)] for k, s in enumerate(command.steps, start=1)],
        )
        L.figure("parsed", True)
        L.figure("steps", len(command.steps))
        first = command.steps[0]
        L.viewer.task(names, first.query, first.terms[0][1], first.terms[0][0])

    # %% one step, two anchors
    # Eq. 1's predicate term and Eq. 4 take every term, so a sample counts only when p_rho passes
    # eps_rho for every (predicate, anchor); iteration 0 samples a mixture of the two anchors'
    # priors.  The plan is then judged by physics: teleported, 500 steps, ground truth on both.
    if command is not None:
        problem = problem_for(obs.points, obs.labels, obs.camera, first)
        result = find_placement(problem, parts.preset(DEFAULT_PRESET, rel, disc), seed=L.args.seed)
        show_plan(L.viewer, problem, result, name="goal/plan", world=task.world)
        L.figure("first step found", result.found)
        if result.found:
            settled = teleport_and_settle(
                task.world, first.query, first.terms, result.delta, result.o_j, result.query_centroid
            )
            L.say(f"after 500 physics steps: {outcome_text(settled.goal_holds, settled.moved)} (every term judged)")
            L.figure("every term holds", settled.goal_holds)

    # %% the steps in sequence, with the robot
    # Each step is sensed again, planned within reach and on what the camera saw, picked and
    # placed; at the end the ground truth judges every step's goal once more.
    if command is not None:
        out = run_sequence(
            task.world, steps_of(command), parts.preset(DEFAULT_PRESET, rel, disc), IK(), L.args.seed, obs
        )
        for k, s in enumerate(out.steps, start=1):
            L.viewer.step(f"step {k}: {command.steps[k - 1].describe(names)}")
            if s.execution is not None:
                show_execution(L.viewer, task.world, s.execution)
            L.say(f"step {k}: planned {s.planned}, grasped {s.grasped}, placed {s.placed} ({s.reason})")
        L.figure("every goal holds at the end", out.success)
