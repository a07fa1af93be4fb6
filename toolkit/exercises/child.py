"""The process a student's code runs in, apart from the grader: `python -m toolkit.exercises.child DIR`.

It reads DIR/request (wire.py: the exercise, the student's file, the pages' folder), makes the
exercise's cases as the grader does, then loads the student's file and runs their function on
each case (the exercise's `ask`, on copies of the case's inputs), and writes DIR/answers: for each
case the answer or the student's error (with their line), whether their function changed its
inputs, and which of the toolkit's own functions for the answer (the exercise's OWN) their code
called.  It then waits for one line on its standard input: "pipeline" runs the exercise's
pipeline stage with their function and writes DIR/staged (its line and page); anything else ends
it.  Only those files go back: the grader judges the answers by its own cases and reference, so
nothing the student's code does here reaches the grade.  An exit before the answers are written
(sys.exit, os._exit, a crash, the time limit) is reported by the grader as a failure.
"""

import copy
import importlib
import sys

import numpy as np

from . import wire
from .loading import StudentError, load, where


class OwnCalls:
    """The exercise's OWN functions ("module.name"), wrapped where they are defined before the
    student's file loads, so a call of one from inside the student's function is noted; as a
    context, put back as they were at its end."""

    def __init__(self, names):
        self.inside, self.called, self.kept = False, [], []
        for dotted in names:
            module, name = dotted.rsplit(".", 1)
            mod = importlib.import_module(module)
            self.kept.append((mod, name, getattr(mod, name)))
            setattr(mod, name, self._watch(getattr(mod, name), dotted))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for mod, name, fn in self.kept:
            setattr(mod, name, fn)

    def _watch(self, fn, dotted):
        def watched(*a, **kw):
            if self.inside and dotted not in self.called:
                self.called.append(dotted)
            return fn(*a, **kw)

        return watched


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or hasattr(a, "detach"):
        return type(a) is type(b) and a.shape == b.shape and bool((a == b).all())
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return True


def _one(ex, student, case, own, path) -> dict:
    kept, given = copy.deepcopy(case["args"]), copy.deepcopy(case["args"])
    own.inside = True
    try:
        answer = ex.ask(student, given) if hasattr(ex, "ask") else student(*given)
    except NotImplementedError:
        return {"error": f"{ex.NAME} is not written yet: it still raises NotImplementedError"}
    except BaseException as e:  # SystemExit, KeyboardInterrupt and a student's own BaseException are theirs too
        return {"error": f"your {ex.NAME} raised {where(e, path)}"}
    finally:
        own.inside = False
    changed = [k for k, (a, b) in enumerate(zip(kept, given)) if not _same(a, b)]
    return {"answer": answer, "changed": changed}


def answers(ex, path: str, own: OwnCalls):
    """(the student's function or None, the reply: the answers, or the error that stopped them)."""
    cases = ex.cases()  # made before the student's file loads: their code cannot change them
    try:
        student = load(path, ex.NAME)
    except StudentError as e:
        return None, {"error": str(e)}
    got = [_one(ex, student, case, own, path) for case in cases]
    return student, {"answers": got, "own": own.called}


def main(folder: str) -> None:
    request = wire.load(f"{folder}/request")
    ex = importlib.import_module(f".{request['module']}", __package__)
    try:
        student, reply = answers(ex, request["path"], OwnCalls(getattr(ex, "OWN", ())))
    except BaseException as e:  # the exercise's own code failed on what the student's code left behind
        student, reply = None, {"error": f"the check could not go on: {where(e, request['path'])}"}
    wire.save(f"{folder}/answers", reply)
    if student is None or sys.stdin.readline().strip() != "pipeline":
        return
    try:
        effect, page = ex.pipeline(student, request["out"])
        staged = {"effect": effect, "page": page}
    except BaseException as e:
        staged = {"error": f"your {ex.NAME} raised {where(e, request['path'])}"}
    wire.save(f"{folder}/staged", staged)


if __name__ == "__main__":
    main(sys.argv[1])
