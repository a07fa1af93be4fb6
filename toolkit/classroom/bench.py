"""`bench classroom`: from a warm server (models loaded, scene made), a typed command's time to its
first drawn iteration and to its final placement, through the HTTP API as the page uses it."""

import asyncio
import json
import threading
import time
import urllib.request

import numpy as np
import tornado.ioloop

from ..trust import new_token
from .server import serve
from .session import Session

DIRECTIONS = ("left of", "in front of", "right of", "behind")  # the commands' relations, scene by scene


def _start(session, token: str) -> dict:
    """The server on its own thread and loop: {"server", "port", "loop"}."""
    box, ready = {}, threading.Event()

    def serve_forever():
        asyncio.set_event_loop(asyncio.new_event_loop())
        box["server"], box["port"] = serve(session, 8480, token)
        box["loop"] = tornado.ioloop.IOLoop.current()
        ready.set()
        box["loop"].start()

    threading.Thread(target=serve_forever, daemon=True).start()
    ready.wait()
    return box


def _timed(call, s: int) -> dict:
    """One scene: a new scene, a command typed about its first two objects, timed until planned."""
    names = [o["name"] for o in call("scene", {"seed": s})["objects"]]
    command = f"put the {names[0]} {DIRECTIONS[s % 4]} the {names[1]}"
    page0, t0 = call("status")["page"], time.perf_counter()
    call("plan", {"command": command})
    first = None
    while True:
        st = call("status")
        if first is None and st["page"] > page0:
            first = time.perf_counter() - t0
        if not st["running"]:
            break
        time.sleep(0.01)
    found = "every step found" in st["message"]
    return {
        "command": command,
        "seen_first_s": first,
        "seen_final_s": time.perf_counter() - t0,
        **st["timing"],
        "found": found,
    }


def bench(scenes: int, checkpoints: str | None = None) -> dict:
    """The medians over `scenes` scenes (and each scene's row)."""
    token = new_token()
    box = _start(Session(checkpoints, 0), token)
    url = f"http://127.0.0.1:{box['port']}/api/"

    def call(path, body=None):
        data = None if body is None else json.dumps(body).encode()
        headers = {"X-Token": token, "Content-Type": "application/json"}
        with urllib.request.urlopen(urllib.request.Request(url + path, data, headers)) as r:
            return json.loads(r.read())

    rows = [_timed(call, s) for s in range(scenes)]
    box["loop"].add_callback(box["loop"].stop)

    def med(k):
        return float(np.median([r[k] for r in rows if r.get(k) is not None]))

    return {
        "scenes": scenes,
        "first_iteration_s_median": med("first_iteration_s"),
        "final_s_median": med("final_s"),
        "seen_first_s_median": med("seen_first_s"),
        "seen_final_s_median": med("seen_final_s"),
        "first_iteration_s_max": max(r.get("first_iteration_s", 0) for r in rows),
        "rows": rows,
    }
