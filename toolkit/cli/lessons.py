"""`lessons`: run every lesson (headless) and the demo, and write a start page linking their pages.
With --try-this each lesson also runs with its "Try this" options, into <out>/<lesson>/try_this/:
an instructor checks every variant a class will run."""

import html
import json
import os
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

from tqdm import tqdm

from ..options import workers, writable_dir
from . import COMMANDS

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


RUNNING = set()  # the lessons' processes now running, stopped (by their ids) if `lessons` is stopped


def _run_lesson(cmd, folder, env=None):
    """Run one lesson (or the demo) into `folder`, its output kept in log.txt; its return code."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "log.txt"), "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        RUNNING.add(proc)
        try:
            return proc.wait()
        except BaseException:  # stopped while waiting in this thread (the demo): the child stops too
            _stop_running()
            raise
        finally:
            RUNNING.discard(proc)


def _stop_running():
    """Stop every lesson still running (SIGTERM, then SIGKILL after 10 s) and wait for each."""
    for proc in list(RUNNING):
        proc.terminate()
    for proc in list(RUNNING):
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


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


def _try_this(script, folder, env) -> int:
    """The lesson run again with the "Try this" options its summary names, into folder/try_this."""
    with open(os.path.join(folder, "summary.json")) as fh:
        options = shlex.split(json.load(fh)["try_this"] or "")[2:]  # after "python lessons/<lesson>.py"
    there = os.path.join(folder, "try_this")
    return _run_lesson([sys.executable, script, "--headless", "--out", there, *options], there, env)


def main(a):
    writable_dir(a.out)
    names = sorted(f[:-3] for f in os.listdir(LESSONS) if f[:2].isdigit() and f.endswith(".py"))
    names = _chosen(names, a.only)
    # several at once: each process keeps to one thread, so they share the cores instead of crowding them
    env = dict(os.environ, OMP_NUM_THREADS="1") if a.jobs > 1 else None

    def one(name):
        folder = os.path.join(a.out, name)
        script = os.path.join(LESSONS, name + ".py")
        rc, log = _run_lesson([sys.executable, script, "--headless", "--out", folder], folder, env), folder
        if rc == 0 and a.try_this:
            rc, log = _try_this(script, folder, env), os.path.join(folder, "try_this")
        return name, folder, rc, os.path.join(log, "log.txt")

    done = {}
    with ThreadPoolExecutor(a.jobs) as pool, tqdm(total=len(names), desc="lessons", file=sys.stderr) as bar:
        try:
            for name, folder, rc, log in pool.map(one, names):
                done[name] = (folder, rc, log)
                bar.update()
        except BaseException:  # stopped (Ctrl-C, SIGTERM): the lessons running stop first
            pool.shutdown(wait=False, cancel_futures=True)
            _stop_running()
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
        rc = _run_lesson([sys.executable, "-m", "toolkit", "demo", "--headless", "--out", folder], folder)
        if rc != 0:
            raise RuntimeError(f"the demo failed (exit {rc}); its output is in {os.path.join(folder, 'log.txt')}")
    path = os.path.join(a.out, "index.html")
    with open(path, "w") as fh:
        fh.write(start_page(cards, demo=not a.no_demo))
    print(f"start page: {path} ({len(cards)} lessons{'' if a.no_demo else ' and the demo'})")


def start_page(cards, demo=True) -> str:
    """The start page: each lesson's title, one-line summary, key figure and thumbnail, linking to its page."""
    items = []
    for name, s in cards:
        figures = list(s["figures"].items())
        key = f"{html.escape(figures[0][0])}: <b>{html.escape(_fmt(figures[0][1]))}</b>" if figures else ""
        thumb = f'<img src="{name}/thumbnail.png" alt="">' if s.get("thumbnail") else ""
        items.append(
            f'<a class="card" href="{name}/{s["page"]}">{thumb}<h2>{html.escape(s["title"])}</h2>'
            f'<p>{html.escape(s["summary"])}</p><p class="fig">{key}</p>'
            f'<p class="t">{s["seconds"]:.0f} s to run</p></a>'
        )
    if demo:
        items.append(
            '<a class="card" href="demo/demo.html"><img src="demo/thumbnail.png" alt="">'
            "<h2>The demo: the whole job</h2><p>A kitchen task "
            "sensed, planned, picked and placed by the Panda, and measured by physics.</p></a>"
        )
    return f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Semantic placement: the lessons</title>
<style>body{{font:15px/1.45 Georgia,serif;margin:24px;background:#fbfaf7;color:#222}}
.grid{{display:grid;grid-template-columns:repeat(auto-fill,minmax(300px,1fr));gap:16px}}
.card{{display:block;background:#fff;border:1px solid #ddd;border-radius:6px;padding:10px 14px;color:inherit;
text-decoration:none}} .card:hover{{border-color:#d6336c}} .card img{{width:100%;border-radius:4px}}
.card h2{{font-size:17px;margin:8px 0 4px}} .fig{{font-family:sans-serif;font-size:13px}}
.t{{color:#777;font-size:12px}}
</style></head><body><h1>Predicting stable configurations for semantic placement: the lessons</h1>
<p>Paxton et al., CoRL 2021, in MuJoCo. Each lesson is a plain script (<code>lessons/</code>); its page shows
its text, its code cell by cell and every step in 3D. Use Previous / Next or the arrow keys.</p>
<div class="grid">{"".join(items)}</div>{_exercises()}</body></html>"""


def _exercises() -> str:
    """The start page's list of exercises, each with the command that writes its starter."""
    from ..exercises import CATALOGUE

    rows = "".join(
        f"<li><b>{n}</b> (lesson {html.escape(lesson)}): {html.escape(task)}; you write <code>{name}</code>."
        f" <code>python -m toolkit exercise {n} --out my_work</code>, then <code>python -m toolkit check {n}</code>"
        "</li>"
        for n, (_, name, lesson, task) in CATALOGUE.items()
    )
    return (
        "<h2>Exercises</h2><p>Each writes one piece of the method; <code>check</code> grades it against the toolkit's"
        " own and runs it in the pipeline beside it (<code>check --all my_work</code>: every exercise, one table).</p>"
        f"<ul>{rows}</ul>"
    )


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)
