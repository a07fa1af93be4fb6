"""`bench classroom`: a warm server driven through its HTTP API as the page drives it.

One student alone, scene by scene: a new scene, its checked example (the time until it is ready),
typed: its time to the first drawn iteration and to the final placement, then Execute: its wall
time until the outcome is known (`execute_s`), until the end-state page is drawn (`end_state_s`),
and the arm's frames the page received a second while it ran (`execute_fps`, the page's own
polling of /api/live).  With `students` > 1, that many students join at once, each on their own
scene, read it and type a command about their first two objects (`think`), plan it, look at the
plan and Execute it where it was found: their times from click to first drawn iteration and to
the outcome, and what the queue did.
`cluster`: the room's work runs on that Dask scheduler's workers (`classroom --cluster`).
"""

import asyncio
import json
import threading
import time
import urllib.request

import numpy as np
import tornado.ioloop

from ..sizes import FULL
from ..trust import new_token
from ..viewer.classroom_page import LIVE_MS, POLL_MS
from .room import Room
from .server import serve

DIRECTIONS = ("left of", "in front of", "right of", "behind")  # the commands' relations, student by student
JOIN_SPACING_S = 0.1  # our choice: students join this far apart (a class opening the URL)
FIGURES = {  # the figure -> the row's key (the plan's timing, then the execution's)
    "first_iteration_s": "first_iteration_s",
    "final_s": "final_s",
    "execute_s": "execute_execute_s",
    "end_state_s": "execute_end_state_s",
    "execute_fps": "execute_fps",
}


def _start(room, token: str) -> dict:
    """The server on its own thread and loop: {"server", "port", "loop"}."""
    box, ready = {}, threading.Event()

    def serve_forever():
        asyncio.set_event_loop(asyncio.new_event_loop())
        box["server"], box["port"] = serve(room, 8480, token)
        box["loop"] = tornado.ioloop.IOLoop.current()
        ready.set()
        box["loop"].start()

    threading.Thread(target=serve_forever, daemon=True).start()
    ready.wait()
    return box


def _caller(port: int, token: str, student: str):
    url = f"http://127.0.0.1:{port}/api/"

    def call(path, body=None):
        data = None if body is None else json.dumps(body).encode()
        headers = {"X-Token": token, "X-Student": student, "Content-Type": "application/json"}
        with urllib.request.urlopen(urllib.request.Request(url + path, data, headers), timeout=600) as r:
            return json.loads(r.read())

    return call


def _wait(call, live=False) -> tuple:
    """(status when idle, seconds until idle, frames of /api/live seen while it ran)."""
    t0, frames, last = time.perf_counter(), 0, None
    while True:
        st = call("live" if live else "status")
        if live and st.get("pose") is not None and st["n"] != last:
            frames, last = frames + 1, st["n"]
        if not st["running"]:
            return call("status"), time.perf_counter() - t0, frames
        time.sleep((LIVE_MS if live else POLL_MS) / 1000)  # as often as the page asks


def _example(call) -> tuple:
    """(the checked example command or None, seconds until it was ready)."""
    t0 = time.perf_counter()
    while (call("status")["example"] or {}).get("checking"):
        time.sleep(POLL_MS / 1000)
    ex = call("status")["example"] or {}
    return (ex.get("command") if ex.get("checked") else None), time.perf_counter() - t0


def _one_student(call, k: int, think=None) -> dict:
    """Join, (alone, think None: take the scene's checked example at once; in a crowd: think for a
    time drawn in the range `think`, type), plan the command and Execute it."""
    alone = think is None
    think = (0.0, 0.0) if alone else np.random.default_rng(k).uniform(*think, 2)
    st = _wait(call)[0]  # a student's first call makes their session and its first scene
    names = [o["name"] for o in st["objects"]]
    command, example_s = _example(call) if alone else (None, None)
    command = command or f"put the {names[0]} {DIRECTIONS[k % 4]} the {names[1]}"
    time.sleep(think[0])
    call("parse", {"command": command})  # the parse as typed
    call("plan", {"command": command})
    st, seen_final, _ = _wait(call)
    row = {"seed": st["seed"], "command": command, "example_s": example_s, "seen_final_s": seen_final}
    row.update(st["timing"])
    row["found"] = bool(st["planned"])
    if row["found"]:
        time.sleep(think[1])
        call("execute", {})
        st, wall, frames = _wait(call, live=True)
        row.update({f"execute_{key}": v for key, v in st["timing"].items()})
        row["execute_fps"] = frames / max(st["timing"].get("execute_s", wall), 1e-9)
        row["every_goal_holds"] = bool(st["outcome"] and st["outcome"]["every_goal_holds_at_end"])
    return row


def _figures(rows: list, prefix: str = "") -> dict:
    def stat(key, q):
        got = [r[key] for r in rows if r.get(key) is not None]
        return round(float(np.percentile(got, q)), 3) if got else None

    out = {}
    for name, key in FIGURES.items():
        out[f"{prefix}{name}_median"], out[f"{prefix}{name}_p90"] = stat(key, 50), stat(key, 90)
    out[f"{prefix}waited_s_median"] = stat("waited_s", 50)
    out[f"{prefix}planned"] = sum(r["found"] for r in rows)
    out[f"{prefix}every_goal_holds"] = sum(bool(r.get("every_goal_holds")) for r in rows)
    return out


def _crowd(port, token, students: int, think: tuple) -> list:
    calls = [_caller(port, token, f"student-{k:03d}") for k in range(students)]
    rows = [None] * students

    def one(k):
        rows[k] = _one_student(calls[k], k, think)

    threads = [threading.Thread(target=one, args=(k,)) for k in range(students)]
    for t in threads:
        t.start()
        time.sleep(JOIN_SPACING_S)
    for t in threads:
        t.join()
    return rows


def _rss_mb() -> float:
    """This process's resident memory (MB), from /proc (0 where there is none)."""
    try:
        with open("/proc/self/status") as fh:
            return next(int(line.split()[1]) for line in fh if line.startswith("VmRSS:")) / 1024
    except (OSError, StopIteration):
        return 0.0


def bench(scenes: int, checkpoints=None, students: int = 1, cluster=None, think=FULL.bench_classroom_think) -> dict:
    """One student alone on `scenes` scenes (their medians, and `execute_fps` at the top level); with
    students > 1 the figures of that many students at once beside them, each thinking for `think`
    seconds before each click."""
    token, room = new_token(), Room(checkpoints, 0, cluster=cluster, joins_per_minute=10_000)  # one address: the bench
    box = _start(room, token)
    try:
        alone = [_one_student(_caller(box["port"], token, f"student-alone-{s:02d}"), s) for s in range(scenes)]
        out = {"scenes": scenes, "cluster": cluster, "slots": room.queue.slots, **_figures(alone)}
        out["execute_fps"] = out.pop("execute_fps_median")
        examples = [r["example_s"] for r in alone if r["example_s"] is not None]
        out["example_s_median"] = round(float(np.median(examples)), 3) if examples else None
        out["rows"] = alone
        if students > 1:
            before = _rss_mb()
            crowd = _crowd(box["port"], token, students, think)
            out.update({"students": students, "think_s": list(think), **_figures(crowd, "students_")})
            out["queue_longest"] = room.queue.most_waiting
            out["memory_mb_per_session"] = round((_rss_mb() - before) / students, 1)  # the server's, this process's
            out["student_rows"] = crowd
    finally:
        box["loop"].add_callback(box["loop"].stop)
        room.close()
    return out
