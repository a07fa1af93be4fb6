"""Exercises: every starter fails its check; a right solution passes it (and runs in the pipeline);
each plausible wrong solution fails with the message that names its mistake; a student's code runs
apart (an endless loop, an exit, a BaseException, a patched grader, the toolkit's own function,
too much memory: each a failure said as such); and the commands behave."""

import contextlib
import io
import re

import pytest
from exercise_answers import APART, RIGHT, WRONG

from toolkit.exercises import CATALOGUE, exercise, file_name
from toolkit.exercises.child import OwnCalls, answers
from toolkit.exercises.grading import Report, judge_reply, say


def _run(*args):
    """The command line in this process (the scenes the checks build are made once): (exit, stdout, stderr)."""
    from toolkit.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def test_every_lesson_from_02_to_10_has_an_exercise_and_every_module_its_catalogue_entry():
    assert {c[2][:2] for c in CATALOGUE.values()} == {f"{k:02d}" for k in range(2, 11)}
    for n, (_, name, _, _) in CATALOGUE.items():
        assert (exercise(n).NUMBER, exercise(n).NAME) == (n, name)
    assert exercise("3") is exercise("03") and exercise("8b") is exercise("08b")


def test_the_list_is_one_line_an_exercise_number_first():
    rc, out, _ = _run("exercise", "--list")
    lines = out.splitlines()
    assert rc == 0 and [line.split()[0] for line in lines] == list(CATALOGUE)
    assert all(f"lesson {CATALOGUE[line.split()[0]][2]}" in line for line in lines)


def _judged_here(number, code, tmp_path) -> str:
    """The report on `code` as a check gives it, its answers computed in this process by the
    child's own code (child.answers), which a check runs apart."""
    ex = exercise(number)
    path = tmp_path / file_name(number)
    path.write_text(code)
    with OwnCalls(getattr(ex, "OWN", ())) as own:
        _, reply = answers(ex, str(path), own)
    report = judge_reply(ex, ex.cases(), reply, Report(ex.NUMBER, ex.NAME))
    out = io.StringIO()
    say(report, out)
    return report, out.getvalue()


@pytest.mark.parametrize("number", list(CATALOGUE))
def test_the_starter_fails_and_a_right_solution_passes(number, tmp_path):
    rc, out, _ = _run("exercise", number, "--out", str(tmp_path))
    path = tmp_path / file_name(number)
    assert rc == 0 and out.strip() == str(path) and [p.name for p in tmp_path.iterdir()] == [path.name]
    report, said = _judged_here(number, path.read_text(), tmp_path)
    assert not report.passed and "not written yet" in said
    report, said = _judged_here(number, RIGHT[number], tmp_path)
    assert report.passed, said


@pytest.mark.parametrize("number", list(CATALOGUE))
def test_every_plausible_wrong_solution_fails_with_its_mistake_named(number, tmp_path):
    assert len(WRONG[number]) >= 3
    for code, words in WRONG[number]:
        report, said = _judged_here(number, code, tmp_path)
        assert not report.passed and report.mistake and words in report.mistake, (words, said)
        assert "Traceback" not in said


@pytest.mark.parametrize("what", list(APART))
def test_a_students_code_runs_apart_and_what_it_does_there_is_a_failure(what, tmp_path):
    code, words = APART[what]
    path = tmp_path / file_name("05")
    path.write_text(code)
    rc, out, err = _run("check", "05", "--file", str(path), "--timeout", "8")
    assert rc == 1 and "FAILED" in out and words in out, out
    assert "Traceback" not in out + err


def test_a_starter_is_kept_without_force(tmp_path):
    assert _run("exercise", "05", "--out", str(tmp_path))[0] == 0
    (tmp_path / "ex05_f1.py").write_text("my work")
    rc, _, err = _run("exercise", "05", "--out", str(tmp_path))
    assert rc == 2 and "--force" in err and (tmp_path / "ex05_f1.py").read_text() == "my work"
    assert _run("exercise", "05", "--out", str(tmp_path), "--force")[0] == 0
    assert "NotImplementedError" in (tmp_path / "ex05_f1.py").read_text()


def test_a_students_exception_is_theirs_with_its_line(tmp_path):
    path = tmp_path / "ex05_f1.py"
    path.write_text("def f1(pred, true):\n    tp = (pred & true).sum()\n    return tp / 0.0 + undefined_name\n")
    rc, out, err = _run("check", "05", "--file", str(path))
    assert rc == 1 and "raised NameError" in out and "line 3 of ex05_f1.py" in out and "Traceback" not in out + err
    path.write_text("def f1(pred, true)\n    return 1\n")
    rc, out, _ = _run("check", "05", "--file", str(path))
    assert rc == 1 and "does not load" in out and "line 1" in out


def test_right_solutions_pass_in_the_pipeline_and_check_all_gives_one_table(tmp_path):
    for n in ("03", "08", "09"):
        (tmp_path / file_name(n)).write_text(RIGHT[n])
    (tmp_path / file_name("05")).write_text(WRONG["05"][0][0])  # one that fails, for the table
    rc, out, err = _run("check", "--all", str(tmp_path), "--out", str(tmp_path / "pages"))
    assert rc == 1, err
    rows = {line.split()[0]: line for line in out.splitlines()[1:-1]}
    assert list(rows) == ["03", "05", "08", "09"] and out.splitlines()[-1] == "3 of 4 passed"
    assert "accuracy" in rows["05"] and rows["05"].split()[2] != rows["05"].split()[4]
    for n in ("03", "08", "09"):
        passed, cases = rows[n].split()[2], rows[n].split()[4]
        assert passed == cases and "your" in rows[n], rows[n]  # the pipeline's comparison, the student's beside
    for n in ("03", "08"):  # the same part on the same seeds: the same plans, judged the same
        counts = re.search(r"toolkit (\d+) / (\d+), yours (\d+) / (\d+)", rows[n]).groups()
        assert counts[:2] == counts[2:], rows[n]
    assert (tmp_path / "pages" / "check_08.html").exists() and (tmp_path / "pages" / "check_03.html").exists()


@pytest.mark.parametrize("given", ["a folder", "a text file"])
def test_a_folder_or_a_file_that_is_not_python_is_said_so(given, tmp_path):
    path = tmp_path if given == "a folder" else tmp_path / "notes.txt"
    if given != "a folder":
        path.write_text("def left_of(*a): return True")
    rc, out, err = _run("check", "03", "--file", str(path))
    assert rc == 1 and ("is a folder" in out or "not a Python file" in out) and "Traceback" not in out + err
