"""`lessons`: run every lesson (headless) and the demo, and write a start page linking their pages.
With --try-this each lesson also runs with its "Try this" options, into <out>/<lesson>/try_this/:
an instructor checks every variant a class will run."""

import json
import os
import shlex
import sys
from concurrent.futures import ThreadPoolExecutor

from tqdm import tqdm

from ..options import workers, writable_dir
from . import COMMANDS
from .lesson_runs import LessonRuns
from .start_page import start_page

LESSONS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "lessons")


def add_commands(sub):
    p = sub.add_parser("lessons", help=COMMANDS["lessons"][1])
    p.add_argument("--out", default="out/lessons", help="where the pages and index.html go")
    p.add_argument("--only", default=None, help="comma-separated lesson numbers, e.g. 01,08 (default: all)")
    p.add_argument("--no-demo", action="store_true", help="leave the demo out")
    p.add_argument("--jobs", type=workers, default=2, help="lessons run at once, each its own process (default 2)")
    p.add_argument(
        "--try-this", action="store_true", help="also run each lesson with its Try this options (<lesson>/try_this)"
    )
    p.set_defaults(fn=main)


def _chosen(names, only):
    """The lessons --only names (e.g. "01,08"), each of which must exist."""
    if not only:
        return names
    wanted = [w.strip() for w in only.split(",") if w.strip()]
    unknown = [w for w in wanted if w not in {n[:2] for n in names}]
    if unknown or not wanted:
        raise ValueError(
            f"--only {only!r}: no lesson {', '.join(unknown) or 'named'};"
            f" the lessons are {names[0][:2]} to {names[-1][:2]}"
        )
    return [n for n in names if n[:2] in wanted]


def _try_this(runs, script, folder, env) -> int:
    """The lesson run again with the "Try this" options its summary names, into folder/try_this."""
    with open(os.path.join(folder, "summary.json")) as fh:
        options = shlex.split(json.load(fh)["try_this"] or "")[2:]  # after "python lessons/<lesson>.py"
    there = os.path.join(folder, "try_this")
    return runs.run([sys.executable, script, "--headless", "--out", there, *options], there, env)


def main(a):
    writable_dir(a.out)
    names = sorted(f[:-3] for f in os.listdir(LESSONS) if f[:2].isdigit() and f.endswith(".py"))
    names = _chosen(names, a.only)
    # several at once: each process keeps to one thread, so they share the cores instead of crowding them
    env = dict(os.environ, OMP_NUM_THREADS="1") if a.jobs > 1 else None
    runs = LessonRuns()

    def one(name):
        folder = os.path.join(a.out, name)
        script = os.path.join(LESSONS, name + ".py")
        rc, log = runs.run([sys.executable, script, "--headless", "--out", folder], folder, env), folder
        if rc == 0 and a.try_this:
            rc, log = _try_this(runs, script, folder, env), os.path.join(folder, "try_this")
        return name, folder, rc, os.path.join(log, "log.txt")

    done = {}
    with ThreadPoolExecutor(a.jobs) as pool, tqdm(total=len(names), desc="lessons", file=sys.stderr) as bar:
        try:
            for name, folder, rc, log in pool.map(one, names):
                done[name] = (folder, rc, log)
                bar.update()
        except BaseException:  # stopped (Ctrl-C, SIGTERM): the lessons running stop first
            pool.shutdown(wait=False, cancel_futures=True)
            runs.stop_all()
            raise
    cards = []
    for name in names:
        folder, rc, log = done[name]
        summary = os.path.join(folder, "summary.json")
        if rc != 0 or not os.path.exists(summary):
            raise RuntimeError(f"lesson {name} failed (exit {rc}); its output is in {log}")
        with open(summary) as fh:
            cards.append((name, json.load(fh)))
    if not a.no_demo:
        folder = os.path.join(a.out, "demo")
        rc = runs.run([sys.executable, "-m", "toolkit", "demo", "--headless", "--out", folder], folder)
        if rc != 0:
            raise RuntimeError(f"the demo failed (exit {rc}); its output is in {os.path.join(folder, 'log.txt')}")
    path = os.path.join(a.out, "index.html")
    with open(path, "w") as fh:
        fh.write(start_page(cards, demo=not a.no_demo))
    print(f"start page: {path} ({len(cards)} lessons{'' if a.no_demo else ' and the demo'})")
