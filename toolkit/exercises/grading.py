"""Grading a student's exercise: load their file, run their function on the cases, say each failure
in their terms, then (where the piece fits the pipeline) run it there beside the toolkit's own.

A student's mistake never shows as a traceback: an exception in their code is reported as theirs,
with its line; a file that does not load says why."""

import importlib.util
import linecache
import os
import sys
import traceback
from dataclasses import dataclass, field

MAX_MESSAGES = 3  # our choice: failing cases said in full (the rest counted)


class StudentError(Exception):
    """The student's file or function failed: the message says where, in their file."""


@dataclass
class Report:
    number: str
    name: str
    cases: int = 0  # cases run
    passed_cases: int = 0
    messages: list = field(default_factory=list)  # the first failures, each in the student's terms
    effect: str | None = None  # what the piece does in the pipeline, beside the toolkit's own
    page: str | None = None  # the page with both drawn
    error: str | None = None  # the file or the function could not run

    @property
    def passed(self) -> bool:
        return self.error is None and self.cases > 0 and self.passed_cases == self.cases


def load(path: str, name: str):
    """The function `name` from the student's file, or StudentError saying why not."""
    if not os.path.exists(path):
        raise StudentError(f"no file {path}: write the starter with `python -m toolkit exercise ... --out DIR`")
    spec = importlib.util.spec_from_file_location(f"student_{abs(hash(path))}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as e:
        raise StudentError(f"{path} does not load: {e.msg} at line {e.lineno}") from None
    except Exception as e:
        raise StudentError(f"{path} does not load: {_where(e, path)}") from None
    fn = getattr(module, name, None)
    if not callable(fn):
        raise StudentError(f"{path} defines no function {name}(...): keep the starter's name and signature")
    return fn


def _where(e: BaseException, path: str) -> str:
    """The exception and the line of the student's file it came from."""
    frames = [f for f in traceback.extract_tb(e.__traceback__) if os.path.abspath(f.filename) == os.path.abspath(path)]
    text = f"{type(e).__name__}: {e}".rstrip(": ")
    if frames:
        f = frames[-1]
        line = (linecache.getline(f.filename, f.lineno) or "").strip()
        text += f" (line {f.lineno} of {os.path.basename(path)}: `{line}`)"
    return text


def guarded(fn, path: str):
    """fn, with any exception it raises turned into a StudentError naming the student's line."""

    def call(*args, **kw):
        try:
            return fn(*args, **kw)
        except NotImplementedError:
            raise StudentError(f"{fn.__name__} is not written yet: it still raises NotImplementedError") from None
        except Exception as e:
            raise StudentError(f"your {fn.__name__} raised {_where(e, path)}") from None

    call.__name__ = fn.__name__
    return call


def grade(exercise, path: str, out: str) -> Report:
    """Run the exercise's cases on the student's function; where every case passes and the exercise
    has a pipeline stage, run that too (its line and page go in the report)."""
    report = Report(exercise.NUMBER, exercise.NAME)
    try:
        student = guarded(load(path, exercise.NAME), path)
        for ok, message in exercise.cases(student):
            report.cases += 1
            report.passed_cases += bool(ok)
            if not ok and len(report.messages) < MAX_MESSAGES:
                report.messages.append(message)
        if report.cases > report.passed_cases and hasattr(exercise, "diagnose"):
            named = exercise.diagnose(student)  # the mistake named, where the answers show which it is
            if named:
                report.messages.insert(0, named)
        if report.passed and hasattr(exercise, "pipeline"):
            os.makedirs(out, exist_ok=True)
            report.effect, report.page = exercise.pipeline(student, out)
    except StudentError as e:
        report.error = str(e)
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
    if report.cases - report.passed_cases > len(report.messages):
        print(f"  ... and {report.cases - report.passed_cases - len(report.messages)} more failing cases", file=file)
    if report.effect:
        print(f"  in the pipeline: {report.effect}", file=file)
    if report.page:
        print(f"  page: {report.page}", file=file)
