"""Exercises: a student writes one piece of the method, and `python -m toolkit check N` grades it,
first against the toolkit's own function on cases it says in the student's terms, then (where the
piece fits) inside the real pipeline beside the toolkit's, on the same seeds.

Each exercise is a module here, numbered after its lesson, holding NUMBER, LESSON, NAME, TASK (a
line), STARTER (the student's file), cases(student) -> [(ok, message)] and, where the piece fits
the pipeline, pipeline(student, out) -> (what it changed, the page drawn or None)."""

import importlib
import os

MODULES = {  # number -> module, in the lessons' order
    "02": "ex02_backproject",
    "03": "ex03_left_of",
    "04": "ex04_farthest_points",
    "05": "ex05_f1",
    "06": "ex06_mdn_log_prob",
    "07": "ex07_negative_shift",
    "08": "ex08_refit",
    "08b": "ex08b_motion",
    "09": "ex09_cost",
    "10": "ex10_grasp_frame",
}


def exercise(number: str):
    """The exercise module of `number` ("3", "03" and "08b" alike), or a clear error."""
    digits = number.lower().rstrip("b")
    key = digits.zfill(2) + number.lower()[len(digits) :] if digits.isdigit() else number.lower()
    if key not in MODULES:
        raise ValueError(f"no exercise {number!r}; the exercises are {', '.join(MODULES)} (`exercise --list`)")
    return importlib.import_module(f".{MODULES[key]}", __name__)


def file_name(ex) -> str:
    """The student's file of exercise `ex`: exNN_<name>.py."""
    return f"ex{ex.NUMBER}_{ex.NAME}.py"


def write_starter(number: str, out: str, force: bool = False) -> str:
    """The starter file of exercise `number` in the folder `out`; an existing file is kept unless force."""
    ex = exercise(number)
    path = os.path.join(out, file_name(ex))
    if os.path.exists(path) and not force:
        raise ValueError(f"{path} exists (your work?): it is kept; --force writes the starter over it")
    os.makedirs(out, exist_ok=True)
    with open(path, "w") as fh:
        fh.write(ex.STARTER)
    return path


def listing() -> list:
    """One line an exercise: its number, its lesson, its task."""
    return [f"{n:4s} lesson {exercise(n).LESSON}: {exercise(n).TASK}" for n in MODULES]
