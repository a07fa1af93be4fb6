"""`exercise` and `check`: a student's starter file for an exercise, and its grade."""

import os
import sys

from ..exercises.grading import MEMORY_GB, TIMEOUT_S
from ..options import positive_float, writable_dir
from . import COMMANDS


def add_commands(sub):
    e = sub.add_parser("exercise", help=COMMANDS["exercise"][1])
    e.add_argument("number", nargs="?", default=None, help="the exercise, e.g. 03 or 08b (--list: all of them)")
    e.add_argument("--out", default="my_work", help="the folder its starter file goes in (default my_work)")
    e.add_argument("--force", action="store_true", help="write the starter over a file already there")
    e.add_argument("--list", action="store_true", help="list the exercises, one a line")
    e.set_defaults(fn=exercise)
    c = sub.add_parser("check", help=COMMANDS["check"][1])
    c.add_argument("number", nargs="?", default=None, help="the exercise to grade, e.g. 03")
    c.add_argument("--file", default=None, help="the student's file (default my_work/exNN_<name>.py)")
    c.add_argument("--all", default=None, metavar="DIR", help="grade every exercise file in DIR: one table")
    c.add_argument("--out", default="out/check", help="where the checks' pages go")
    c.add_argument(
        "--timeout",
        type=positive_float,
        default=TIMEOUT_S,
        help=f"seconds the student's code may run (default {TIMEOUT_S})",
    )
    c.add_argument(
        "--memory-gb",
        type=positive_float,
        default=MEMORY_GB,
        help=f"memory the student's code may take, GB of address space (default {MEMORY_GB})",
    )
    c.set_defaults(fn=check)


def exercise(a):
    from ..exercises import exercise as find
    from ..exercises import listing, write_starter

    if a.list or a.number is None:
        print("\n".join(listing()))
        return
    from ..exercises import CATALOGUE

    writable_dir(a.out)
    path = write_starter(a.number, a.out, a.force)
    ex = find(a.number)
    print(path)
    print(
        f"write {ex.NAME} in it (its docstring says what), then: python -m toolkit check {ex.NUMBER} --file {path}",
        file=sys.stderr,
    )
    print(f"its lesson: python lessons/{CATALOGUE[ex.NUMBER][2]}.py", file=sys.stderr)


def check(a):
    from ..exercises import MODULES, exercise, file_name
    from ..exercises.grading import grade, say

    writable_dir(a.out)  # the pages' folder, checked before any grading: no grade is lost to it
    if a.all and (a.number or a.file):
        raise ValueError("check --all DIR grades every exercise file there: give it alone, or `check N --file F`")
    if a.all:
        if not os.path.isdir(a.all):
            raise ValueError(f"no folder {a.all!r} to grade")
        found = [n for n in MODULES if os.path.exists(os.path.join(a.all, file_name(n)))]
        if not found:
            raise ValueError(f"{a.all!r} holds no exercise files (exNN_<name>.py); write one with `exercise N`")
        reports = [grade(exercise(n), os.path.join(a.all, file_name(n)), a.out, a.timeout, a.memory_gb) for n in found]
        print(_table(reports))
        return 0 if all(r.passed for r in reports) else 1
    if a.number is None:
        raise ValueError("name the exercise to check (e.g. `check 03`), or give --all DIR")
    ex = exercise(a.number)
    report = grade(ex, a.file or os.path.join("my_work", file_name(ex)), a.out, a.timeout, a.memory_gb)
    say(report)
    return 0 if report.passed else 1


def _table(reports) -> str:
    lines = [f"{'exercise':10s}{'name':22s}{'cases passed':>14s}  effect in the pipeline"]
    for r in reports:
        cases = "error" if r.error else f"{r.passed_cases} / {r.cases}"
        effect = r.effect or (
            r.error or r.mistake or (r.messages[0] if r.messages else "-") if not r.passed else "(no pipeline stage)"
        )
        lines.append(f"{r.number:10s}{r.name:22s}{cases:>14s}  {effect}")
    passed = sum(r.passed for r in reports)
    lines.append(f"{passed} of {len(reports)} passed")
    return "\n".join(lines)
