"""`eval table1|table2|table3|fig4`: the paper's results, measured."""

import json
import os

from .. import config as C
from ..options import count, positive_int, seed, tasks, writable_dir
from ..planning.settings import PRESET_HELP, PRESETS, check_preset
from . import COMMANDS
from .shared import add_fanout, add_models, add_no_hide, add_object_set, fanout_of, own_objects


def add_commands(sub):
    p = sub.add_parser("eval", help=COMMANDS["eval"][1])
    p.add_argument(
        "what",
        choices=["table1", "table2", "table3", "fig4", "goals", "sequence", "classifier"],
        help="the paper's result to measure, or ours: goals (two anchors), sequence (steps in turn),"
        " classifier (its accuracy per category on the novel objects)",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON (progress goes to stderr)")
    p.add_argument(
        "--data",
        default=None,
        help="table2: held-out scenes, generated with seed 2 if missing (default data/test, with --objects ycb"
        " data/test_ycb)",
    )
    add_models(p, discriminator=True)
    p.add_argument("--examples", type=positive_int, default=3000, help="table2: ordered pairs scored")
    p.add_argument(
        "--draws",
        type=positive_int,
        default=C.RELATION_DRAWS,
        help=f"table2: subsamples of each pair's clouds p_rho is averaged over (default {C.RELATION_DRAWS})",
    )
    p.add_argument(
        "--scenes", type=tasks, default=None, help="table1 / fig4 / goals: tasks (default 100); classifier: scenes (60)"
    )
    p.add_argument("--tasks", type=tasks, default=None, help="sequence: tasks of each length (default 50)")
    p.add_argument(
        "--layout",
        choices=C.LAYOUTS,
        default=C.LAYOUT,
        help="the tasks' scenes: dense (the paper's clutter, default) or sparse (objects apart)",
    )
    add_object_set(p, folder=True)
    p.add_argument(
        "--preset",
        default=None,
        help=f"table1: these presets (comma-separated) instead of the paper's five; {PRESET_HELP}",
    )
    _sizes_and_seeds(p)
    add_fanout(p)
    p.set_defaults(fn=main)


def _sizes_and_seeds(p):
    """The options of where results go, their seeds, trial sets and resuming."""
    p.add_argument("--out", default="out/eval", help="where the JSON, the plot and the run log go")
    p.add_argument("--seed", type=seed, default=0, help="evaluation seed")
    p.add_argument(
        "--support",
        action="store_true",
        help="table1 / fig4: plan with pick and place's support check (ours, planning/seen_scene.py)",
    )
    p.add_argument(
        "--sets", type=tasks, default=1, help="table3: this many trial sets (seeds seed, seed+1, ...), pooled"
    )
    p.add_argument(
        "--replans",
        type=count,
        default=None,
        help="table3 / sequence: how often a trial or step may plan again where a plan gives the arm nothing"
        " to execute (default: robot.pipeline.REPLANS; 0: one plan)",
    )
    add_no_hide(p, "table1 / fig4 / table3: ")
    p.add_argument(
        "--no-resume",
        "--fresh",
        dest="no_resume",
        action="store_true",
        help="table1 / fig4 / table3 / goals / sequence: start afresh instead of resuming from <out>/<what>.log.jsonl",
    )


def main(a):
    from ..eval.setup import EvalSetup

    writable_dir(a.out)
    kitchen, own, left_out = own_objects(a)
    if own and a.what not in ("table1", "table3"):
        raise ValueError(
            f"--objects {a.objects}: a folder of meshes is for table1 and table3; {a.what} takes a set name"
        )
    fan = fanout_of(a)
    if a.what == "table2":
        return _table2(a, fan)
    hide, resume = not a.no_hide, not a.no_resume
    setup = EvalSetup(
        a.out, a.seed, a.checkpoints, a.discriminator, hide, a.support, resume, a.layout, kitchen, fan, queries=own
    )
    out, text = _evaluate(a, setup, own)
    out["left_out"] = left_out  # the meshes of --objects DIR that could not be used, each with why
    print(json.dumps(out) if a.json else text(out))


def _evaluate(a, setup, own) -> tuple:
    """The evaluation a.what on `setup`, at the sizes a.sizes gives where the options name none:
    its results and the function that writes them as text."""
    from ..eval.classifier import classifier_accuracy, format_classifier
    from ..eval.fig4 import fig4, format_fig4
    from ..eval.goals import format_goals, goals
    from ..eval.sequence import format_sequence, sequence
    from ..eval.table1 import format_table1, table1
    from ..eval.table3 import format_table3, queries, table3
    from ..robot.pipeline import REPLANS

    scenes = a.scenes or a.sizes.eval_scenes
    replans = REPLANS if a.replans is None else a.replans
    if a.what == "table1":
        presets = tuple(a.preset.split(",")) if a.preset else PRESETS
        for p in presets:
            check_preset(p)
        return table1(setup, scenes, presets), format_table1
    if a.what == "fig4":
        return fig4(setup, scenes), format_fig4
    if a.what == "goals":
        return goals(setup, scenes), format_goals
    if a.what == "classifier":
        return classifier_accuracy(setup, a.scenes or a.sizes.classifier_scenes), format_classifier
    if a.what == "sequence":
        tasks = a.tasks or a.sizes.sequence_tasks
        return sequence(setup, tasks, a.sizes.sequence_lengths, replans), format_sequence
    objects = tuple(q.name for q in own) or queries(a.objects)
    objects = objects[: a.sizes.table3_own_objects if own else a.sizes.table3_objects]
    return table3(setup, a.sets, a.sizes.table3_trials, objects, replans), format_table3


def _table2(a, fan):
    """Table 2 on the held-out scenes (generated first where missing, on the fan-out's workers)."""
    from ..eval.table2 import ensure_test_data, format_table2, table2

    folder = a.data or ("data/test" if a.objects == "procedural" else f"data/test_{a.objects}")
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise ValueError(f"--data {folder!r} is a file: give a dataset folder (it is generated there where missing)")
    workers = fan.workers if fan.workers > 1 else None
    data = ensure_test_data(folder, a.sizes.held_out_scenes, workers, a.objects, fan.cluster)
    auc = a.sizes.auc_examples
    out = table2(data, a.checkpoints, a.discriminator, a.examples, a.seed, auc, a.draws) | {"objects": a.objects}
    print(json.dumps(out) if a.json else format_table2(out))
