"""Exercises: a student writes one piece of the method, and `python -m toolkit check N` grades it,
first against the toolkit's own function on cases it says in the student's terms, then (where the
piece fits) inside the real pipeline beside the toolkit's, on the same seeds.

Each exercise is a module here, numbered after its lesson (CATALOGUE), holding NUMBER, NAME (the
function the student writes), STARTER (the student's file), cases(student) -> [(ok, message)],
perhaps diagnose(student) (the mistake named) and, where the piece fits the pipeline,
pipeline(student, out) -> (what it changed, the page drawn or None)."""

import importlib
import os

CATALOGUE = {  # number -> (module, the function the student writes, its lesson, its task), in the lessons' order
    "02": ("ex02_backproject", "backproject", "02_rgbd_to_point_cloud", "pixels + depth -> a world-frame point cloud"),
    "03": ("ex03_left_of", "left_of", "03_predicates", "the rule baseline's left_of from two seen boxes"),
    "04": (
        "ex04_farthest_points",
        "farthest_point_sample",
        "04_pointnet",
        "farthest-point sampling, PointNet++'s centres",
    ),
    "05": ("ex05_f1", "f1", "05_relation_predictor", "Table 2's F1 of a predicate's predictions"),
    "06": ("ex06_mdn_log_prob", "mdn_log_prob", "06_mdn_prior", "the MDN prior's log-density, yaw wrapped"),
    "07": ("ex07_negative_shift", "negative_shift", "07_discriminator", "the discriminator's 2-15 cm negatives"),
    "08": ("ex08_refit", "fit_gaussian", "08_planner", "the CEM refit of Algorithm 1 from its elites"),
    "08b": ("ex08b_motion", "motion", "08_planner", "the rigid motion M(delta) as a 4x4"),
    "09": ("ex09_cost", "eq1_cost", "09_ablations", "Eq. 1's cost, weighed by lambda_f and lambda_rho"),
    "10": ("ex10_grasp_frame", "grasp_frame", "10_pick_and_place", "a grasp's frame from its approach and closing"),
}
MODULES = {n: c[0] for n, c in CATALOGUE.items()}


def exercise(number: str):
    """The exercise module of `number` ("3", "03" and "08b" alike), or a clear error."""
    digits = number.lower().rstrip("b")
    key = digits.zfill(2) + number.lower()[len(digits) :] if digits.isdigit() else number.lower()
    if key not in MODULES:
        raise ValueError(f"no exercise {number!r}; the exercises are {', '.join(MODULES)} (`exercise --list`)")
    return importlib.import_module(f".{MODULES[key]}", __name__)


def file_name(ex) -> str:
    """The student's file of exercise `ex` (a module, or its number): exNN_<name>.py."""
    number = ex if isinstance(ex, str) else ex.NUMBER
    return f"ex{number}_{CATALOGUE[number][1]}.py"


def for_lesson(lesson: str) -> list:
    """(the command that writes its starter, its task) of each exercise of a lesson (e.g. "08_planner")."""
    return [(f"python -m toolkit exercise {n} --out my_work", c[3]) for n, c in CATALOGUE.items() if c[2] == lesson]


def write_starter(number: str, out: str, force: bool = False) -> str:
    """The starter file of exercise `number` in the folder `out`; an existing file is kept unless force."""
    ex = exercise(number)
    path = os.path.join(out, file_name(ex))
    if os.path.exists(path) and not force:
        raise ValueError(f"{path} exists (your work?): it is kept; --force writes the starter over it")
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, f".{file_name(ex)}.part")
    try:
        with open(tmp, "w") as fh:
            fh.write(ex.STARTER)
        os.replace(tmp, path)  # whole or not at all: a full disk leaves no empty starter to refuse later
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise OSError(e.errno, e.strerror, path) from None
    return path


def listing() -> list:
    """One line an exercise: its number, its lesson, its task."""
    return [f"{n:4s} lesson {c[2]}: {c[3]} (you write {c[1]})" for n, c in CATALOGUE.items()]
