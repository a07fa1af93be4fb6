"""Grading a student's exercise: their function runs apart (child.py, a process of its own with a
time and a memory limit) on the exercise's cases, and the grader judges what comes back against
the toolkit's own answers; where every case passes and the exercise has a pipeline stage, that
runs too (apart as well), beside the toolkit's own.

    report = grade(exercise_module, "my_work/ex03_left_of.py", "out/check", timeout=60)

Each exercise module holds cases() (their inputs and what the judge needs), judge(case, answer)
-> (ok, message in the student's terms), MISTAKES ([(mistaken function, what the mistake is)]),
perhaps OWN (the toolkit's functions that compute the answer), ask(student, args) (how a case is
put to the student's function) and pipeline(student, out).  A mistake is named only where it is
proved: the student's answers are the mistaken function's on every failing case.
"""

import os
import resource
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

from . import wire

MAX_MESSAGES = 3  # our choice: failing cases said in full (the rest counted)
TIMEOUT_S = 60  # our choice: how long a student's code may run for one check (check --timeout)
MEMORY_GB = 4  # our choice: the address space it may take (the toolkit and torch take about 1.5 GB of it)


@dataclass
class Report:
    number: str
    name: str
    cases: int = 0  # cases run
    passed_cases: int = 0
    messages: list = field(default_factory=list)  # the first failures, each in the student's terms
    effect: str | None = None  # what the piece does in the pipeline, beside the toolkit's own
    page: str | None = None  # the page with both drawn
    error: str | None = None  # the file or the function could not run, or the check was not the student's work

    @property
    def passed(self) -> bool:
        return self.error is None and self.cases > 0 and self.passed_cases == self.cases


def _limits(memory_gb: float):
    def apply():
        size = int(memory_gb * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (size, size))

    return apply


def apart(request: dict, timeout: float = TIMEOUT_S, memory_gb: float = MEMORY_GB) -> dict:
    """Run child.py on `request` in a process of its own; its reply, or {"error": why} where it
    ended without one (its time ran out, it exited early, it crashed)."""
    with tempfile.TemporaryDirectory(prefix="toolkit-check-") as d:
        wire.save(f"{d}/request", request)
        cmd = [sys.executable, "-m", "toolkit.exercises.child", d]
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, preexec_fn=_limits(memory_gb), env=env)
        except subprocess.TimeoutExpired:
            return {"error": f"your code ran longer than {timeout:g} s (an endless loop?); check --timeout gives it more"}
        if not os.path.exists(f"{d}/answers.json"):
            tail = (done.stderr.strip().splitlines() or [""])[-1][:200]
            why = "MemoryError: more than the memory a check may use" if "MemoryError" in done.stderr else tail
            return {"error": f"your code ended the check before it answered (exit status {done.returncode}{': ' + why if why else ''})"}
        return wire.load(f"{d}/answers")


def _judged(exercise, cases, answers) -> list:
    """(ok, message) of each case: the student's error, an input changed in place, or the judge's word."""
    out = []
    for case, a in zip(cases, answers):
        if "error" in a:
            out.append((False, f"{case['what']}: {a['error']}"))
        elif a["changed"]:
            out.append((False, f"{case['what']}: your {exercise.NAME} changed its input in place; work on a copy"))
        else:
            out.append(exercise.judge(case, a["answer"]))
    return out


def named_mistake(exercise, cases, answers, judged) -> str | None:
    """The first of the exercise's MISTAKES whose answers are the student's on every failing case."""
    failing = [(c, a) for c, a, (ok, _) in zip(cases, answers, judged) if not ok and "answer" in a]
    if not failing or len(failing) < sum(not ok for ok, _ in judged):
        return None
    for mistaken, message in getattr(exercise, "MISTAKES", ()):
        if all(exercise.matches(c, a["answer"], mistaken(*c["args"])) for c, a in failing):
            return message
    return None


def grade(exercise, path: str, out: str, timeout: float = TIMEOUT_S, memory_gb: float = MEMORY_GB) -> Report:
    """The report of the student's file (see the module's docstring)."""
    report = Report(exercise.NUMBER, exercise.NAME)
    cases = exercise.cases()
    base = {"module": exercise.__name__.rsplit(".", 1)[1], "path": os.path.abspath(path), "out": out}
    reply = apart({**base, "what": "cases", "cases": [{"args": c["args"]} for c in cases]}, timeout, memory_gb)
    if "error" in reply:
        report.error = reply["error"]
        return report
    if reply["own"]:
        names = ", ".join(reply["own"])
        report.error = f"your {exercise.NAME} calls the toolkit's own {names} for its answer: write it yourself"
        return report
    judged = _judged(exercise, cases, reply["answers"])
    report.cases, report.passed_cases = len(judged), sum(bool(ok) for ok, _ in judged)
    report.messages = [m for ok, m in judged if not ok][:MAX_MESSAGES]
    named = named_mistake(exercise, cases, reply["answers"], judged)
    if named:
        report.messages.insert(0, named)
    if report.passed and hasattr(exercise, "pipeline"):
        os.makedirs(out, exist_ok=True)
        staged = apart({**base, "what": "pipeline"}, timeout, memory_gb)
        if "error" in staged:
            report.error = f"in the pipeline: {staged['error']}"
        else:
            report.effect, report.page = staged["effect"], staged["page"]
    return report


def say(report: Report, file=None) -> None:
    """The report as the student reads it (on stdout unless `file`)."""
    file = file or sys.stdout
    head = f"exercise {report.number} ({report.name}):"
    if report.error:
        print(f"{head} FAILED\n  {report.error}", file=file)
        return
    verdict = "passed" if report.passed else "FAILED"
    print(f"{head} {verdict}: {report.passed_cases} of {report.cases} cases", file=file)
    for m in report.messages:
        print(f"  - {m}", file=file)
    if report.cases - report.passed_cases > len(report.messages) - 1:
        more = report.cases - report.passed_cases - len([m for m in report.messages if ":" in m])
        if more > 0:
            print(f"  ... and {more} more failing cases", file=file)
    if report.effect:
        print(f"  in the pipeline: {report.effect}", file=file)
    if report.page:
        print(f"  page: {report.page}", file=file)
