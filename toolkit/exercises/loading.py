"""A student's file loaded, and their errors said in their terms: the exception and the line of
their file it came from, never a traceback."""

import importlib.util
import linecache
import os


class StudentError(Exception):
    """The student's file or function failed: the message says where, in their file."""


def where(e: BaseException, path: str) -> str:
    """The exception and the line of the student's file it came from."""
    import traceback

    frames = [f for f in traceback.extract_tb(e.__traceback__) if os.path.abspath(f.filename) == os.path.abspath(path)]
    text = f"{type(e).__name__}: {e}".rstrip(": ")
    if isinstance(e, SystemExit):
        text = f"SystemExit (it called sys.exit({e.code!r}): a check is never passed by ending it)"
    if frames:
        f = frames[-1]
        line = (linecache.getline(f.filename, f.lineno) or "").strip()
        text += f" (line {f.lineno} of {os.path.basename(path)}: `{line}`)"
    return text


def check_path(path: str) -> None:
    """StudentError where `path` is no Python file to load (a folder, missing, another kind of file)."""
    if os.path.isdir(path):
        raise StudentError(
            f"{path} is a folder: give the exercise's file, e.g. {os.path.join(path, 'ex03_left_of.py')}"
        )
    if not os.path.isfile(path):
        raise StudentError(f"no file {path}: write the starter with `python -m toolkit exercise ... --out DIR`")
    if not path.endswith(".py"):
        raise StudentError(f"{path} is not a Python file: give the .py file the starter was written to")


def load(path: str, name: str):
    """The function `name` from the student's file, or StudentError saying why not."""
    check_path(path)
    spec = importlib.util.spec_from_file_location(f"student_{abs(hash(path))}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as e:
        raise StudentError(f"{path} does not load: {e.msg} at line {e.lineno}") from None
    except BaseException as e:  # a student's file may raise anything while it loads, SystemExit included
        raise StudentError(f"{path} does not load: {where(e, path)}") from None
    fn = getattr(module, name, None)
    if not callable(fn):
        raise StudentError(f"{path} defines no function {name}(...): keep the starter's name and signature")
    return fn
