"""The process a student's code runs in, apart from the grader: `python -m toolkit.exercises.child DIR`.

The grader writes DIR/request (wire.py): the exercise, the student's file, what to do ("cases" or
"pipeline") and, for "cases", the cases.  This process loads the student's file, runs their
function on each case (the exercise's `ask`, on copies of the case's inputs), and writes
DIR/answers: for each case the answer or the student's error (with their line), and whether their
function changed its inputs; and which of the toolkit's own functions for the answer (the
exercise's OWN) their code called.  For "pipeline" it runs the exercise's pipeline stage with
their function and writes its line and page.  Only that file goes back: the grader judges it by
its own reference, so nothing the student's code does here reaches the grade.  An exit before the
answers are written (sys.exit, os._exit, a crash, the time limit) is reported by the grader as a
failure.
"""

import copy
import importlib
import sys

import numpy as np

from . import wire
from .loading import StudentError, load, where


class OwnCalls:
    """The exercise's OWN functions ("module.name"), wrapped where they are defined before the
    student's file loads, so a call of one from inside the student's function is noted."""

    def __init__(self, names):
        self.inside, self.called = False, []
        for dotted in names:
            module, name = dotted.rsplit(".", 1)
            mod = importlib.import_module(module)
            setattr(mod, name, self._watch(getattr(mod, name), dotted))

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
    args = copy.deepcopy(case["args"])
    own.inside = True
    try:
        answer = ex.ask(student, case["args"]) if hasattr(ex, "ask") else student(*case["args"])
    except NotImplementedError:
        return {"error": f"{ex.NAME} is not written yet: it still raises NotImplementedError"}
    except BaseException as e:  # SystemExit, KeyboardInterrupt and a student's own BaseException are theirs too
        return {"error": f"your {ex.NAME} raised {where(e, path)}"}
    finally:
        own.inside = False
    changed = [k for k, (a, b) in enumerate(zip(args, case["args"])) if not _same(a, b)]
    return {"answer": answer, "changed": changed}


def run(request: dict) -> dict:
    ex = importlib.import_module(f".{request['module']}", __package__)
    own = OwnCalls(getattr(ex, "OWN", ()))
    path = request["path"]
    try:
        student = load(path, ex.NAME)
    except StudentError as e:
        return {"error": str(e)}
    if request["what"] == "pipeline":
        effect, page = ex.pipeline(student, request["out"])
        return {"effect": effect, "page": page}
    answers = [_one(ex, student, case, own, path) for case in request["cases"]]
    return {"answers": answers, "own": own.called}


def main(folder: str) -> None:
    request = wire.load(f"{folder}/request")
    try:
        reply = run(request)
    except BaseException as e:  # the exercise's own code failed on what the student's code left behind
        reply = {"error": f"the check could not go on: {where(e, request['path'])}"}
    wire.save(f"{folder}/answers", reply)


if __name__ == "__main__":
    main(sys.argv[1])
