"""`bench classroom`: a warm server (models loaded) driven through its HTTP API as the page drives it.

One student alone, scene by scene: a new scene, its checked example command (the time until it
is ready), typed: its time to the first drawn iteration and to the final placement, then Execute:
its wall time until the outcome is known (`execute_s`, the median; the view follows the arm as it
moves) and until its replay page is drawn (`replay_s_median`).
With `students` > 1, that many students at once, each in their own session, type a command on
their own scene: the time from their click to their first drawn iteration (the queue's wait
included), and what the queue did.
"""

import asyncio
import json
import threading
import time
import urllib.request

import numpy as np
import tornado.ioloop

from .. import config as C
from ..trust import new_token
from .room import Room
from .server import serve

DIRECTIONS = ("left of", "in front of", "right of", "behind")  # the commands' relations, scene by scene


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
        with urllib.request.urlopen(urllib.request.Request(url + path, data, headers)) as r:
            return json.loads(r.read())

    return call


def _wait(call, page0=None):
    """(status when idle, seconds until the page number passed page0, seconds until idle)."""
    t0, first = time.perf_counter(), None
    while True:
        st = call("status")
        if first is None and page0 is not None and st["page"] > page0:
            first = time.perf_counter() - t0
        if not st["running"]:
            return st, first, time.perf_counter() - t0
        time.sleep(0.02)


def _example(call) -> tuple:
    """(the checked example command or None, seconds until it was ready)."""
    t0 = time.perf_counter()
    while (call("status")["example"] or {}).get("checking"):
        time.sleep(0.05)
    ex = call("status")["example"] or {}
    return (ex.get("command") if ex.get("checked") else None), time.perf_counter() - t0


def _one_scene(call, s: int, execute: bool) -> dict:
    """A new scene and a command planned and (if found) executed: alone (execute=True), the scene's
    checked example once it is ready; in a crowd, at once, a command about its first two objects."""
    st = _wait(call)[0]  # a student's first call makes their session and its first scene
    if st["seed"] != s:
        call("scene", {"seed": s})
        st = _wait(call)[0]
    names = [o["name"] for o in st["objects"]]
    command, example_s = _example(call) if execute else (None, None)
    command = command or f"put the {names[0]} {DIRECTIONS[s % 4]} the {names[1]}"
    page0 = call("status")["page"]
    call("plan", {"command": command})
    st, seen_first, seen_final = _wait(call, page0)
    row = {"command": command, "example_s": example_s, "seen_first_s": seen_first, "seen_final_s": seen_final}
    row.update(st["timing"])
    row["found"] = "every step found" in st["message"]
    if execute and row["found"]:
        call("execute", {})
        st, _, _ = _wait(call)
        row["execute_s"] = st["timing"].get("execute_s")  # the arm moved, the object settled and judged
        row["replay_s"] = st["timing"].get("replay_s")  # ... and the replay page drawn
        row["every_goal_holds"] = bool(st["outcome"] and st["outcome"]["every_goal_holds_at_end"])
    return row


def _students(port, token, room, students: int) -> dict:
    """`students` at once, each on their own scene: click-to-first-iteration times and the queue."""
    calls = [_caller(port, token, f"student-{k:03d}") for k in range(students)]
    rows = [None] * students

    def one(k):
        rows[k] = _one_scene(calls[k], 100 + k, execute=False)

    threads = [threading.Thread(target=one, args=(k,)) for k in range(students)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    first = [r["first_iteration_s"] for r in rows if r.get("first_iteration_s") is not None]
    return {
        "students": students,
        "slots": room.queue.slots,
        "first_iteration_s_median_students": float(np.median(first)),
        "first_iteration_s_p90_students": float(np.percentile(first, 90)),
        "waited_s_median_students": float(np.median([r.get("waited_s", 0.0) for r in rows])),
        "queue_longest": room.queue.most_waiting,
        "student_rows": rows,
    }


def bench(scenes: int, checkpoints: str | None = None, students: int = 1) -> dict:
    """The medians over `scenes` scenes for one student alone (and the rows); with students > 1 the
    figures of that many students at once beside them."""
    token, room = new_token(), Room(checkpoints, 0)
    box = _start(room, token)
    alone = _caller(box["port"], token, "student-alone")
    rows = [_one_scene(alone, s, execute=True) for s in range(scenes)]

    def med(k):
        got = [r[k] for r in rows if r.get(k) is not None]
        return float(np.median(got)) if got else None

    out = {
        "scenes": scenes,
        "objects": C.SHOWN_OBJECT_SET,
        "first_iteration_s_median": med("first_iteration_s"),
        "final_s_median": med("final_s"),
        "seen_first_s_median": med("seen_first_s"),
        "seen_final_s_median": med("seen_final_s"),
        "first_iteration_s_max": max(r.get("first_iteration_s", 0) for r in rows),
        "execute_s": med("execute_s"),
        "replay_s_median": med("replay_s"),
        "example_s_median": med("example_s"),
        "executed": sum("execute_s" in r for r in rows),
        "every_goal_holds": sum(bool(r.get("every_goal_holds")) for r in rows),
        "rows": rows,
    }
    if students > 1:
        out.update(_students(box["port"], token, room, students))
    box["loop"].add_callback(box["loop"].stop)
    room.close()
    return out
