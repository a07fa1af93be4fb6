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
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

from . import wire
from .loading import StudentError, check_path

MAX_MESSAGES = 3  # our choice: failing cases said in full (the rest counted)
TIMEOUT_S = 60  # our choice: how long a student's code may run for one check (check --timeout)
MEMORY_GB = 4  # our choice: the address space it may take (the toolkit and torch take about 1.5 GB of it)
POLL_S = 0.05  # how often the grader looks whether the student's process has answered


@dataclass
class Report:
    number: str
    name: str
    cases: int = 0  # cases run
    passed_cases: int = 0
    messages: list = field(default_factory=list)  # the first failing cases, each in the student's terms
    mistake: str | None = None  # the mistake their answers prove (MISTAKES), if one does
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


class Apart:
    """The student's code in a process of its own (child.py), with a time and a memory limit:
    answers() waits for its answers while the grader makes the cases too; stage() asks it for the
    pipeline stage; close() ends it."""

    def __init__(self, exercise, path: str, out: str, timeout: float, memory_gb: float):
        self.dir, self.timeout = tempfile.mkdtemp(prefix="toolkit-check-"), timeout
        module = exercise.__name__.rsplit(".", 1)[1]
        wire.save(f"{self.dir}/request", {"module": module, "path": os.path.abspath(path), "out": out})
        self.log = open(f"{self.dir}/log", "w")
        cmd = [sys.executable, "-m", "toolkit.exercises.child", self.dir]
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=self.log, stderr=self.log, text=True, env=env,
            preexec_fn=_limits(memory_gb),
        )  # fmt: skip

    def _wait_for(self, name: str, started: float) -> dict:
        while not os.path.exists(f"{self.dir}/{name}.json"):
            if self.proc.poll() is not None:
                return {"error": self._ended()}
            if time.monotonic() - started > self.timeout:
                self.proc.kill()
                return {
                    "error": f"your code ran longer than {self.timeout:g} s (an endless loop?); --timeout gives more"
                }
            time.sleep(POLL_S)
        return wire.load(f"{self.dir}/{name}")

    def _ended(self) -> str:
        self.log.flush()
        text = open(f"{self.dir}/log").read()
        if "MemoryError" in text:
            return "your code took more memory than a check may use (--memory-gb gives more)"
        tail = (text.strip().splitlines() or [""])[-1][:200]
        said = f": {tail}" if tail else ""
        return f"your code ended the check before it answered (exit status {self.proc.returncode}){said}"

    def answers(self, started: float) -> dict:
        return self._wait_for("answers", started)

    def stage(self) -> dict:
        self.proc.stdin.write("pipeline\n")
        self.proc.stdin.flush()
        return self._wait_for("staged", time.monotonic())

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write("done\n")
                self.proc.stdin.close()
                self.proc.wait(5)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)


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


def judge_reply(exercise, cases, reply: dict, report: Report) -> Report:
    """The report's verdict on what the student's process answered (child.answers' reply)."""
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
    report.mistake = named_mistake(exercise, cases, reply["answers"], judged)
    return report


def grade(exercise, path: str, out: str, timeout: float = TIMEOUT_S, memory_gb: float = MEMORY_GB) -> Report:
    """The report of the student's file (see the module's docstring)."""
    report = Report(exercise.NUMBER, exercise.NAME)
    try:
        check_path(path)
    except StudentError as e:
        report.error = str(e)
        return report
    child, started = Apart(exercise, path, out, timeout, memory_gb), time.monotonic()
    try:
        cases = exercise.cases()  # here too, while the child makes its own and runs the student's code
        reply = child.answers(started)
        judge_reply(exercise, cases, reply, report)
        if report.passed and hasattr(exercise, "pipeline"):
            os.makedirs(out, exist_ok=True)
            staged = child.stage()
            if "error" in staged:
                report.error = f"in the pipeline: {staged['error']}"
            else:
                report.effect, report.page = staged["effect"], staged["page"]
    finally:
        child.close()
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
    if report.mistake:
        print(f"  the mistake: {report.mistake}", file=file)
    for m in report.messages:
        print(f"  - {m}", file=file)
    more = report.cases - report.passed_cases - len(report.messages)
    if more > 0:
        print(f"  ... and {more} more failing cases", file=file)
    if report.effect:
        print(f"  in the pipeline: {report.effect}", file=file)
    if report.page:
        print(f"  page: {report.page}", file=file)
