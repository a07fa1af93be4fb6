"""The room's examples, each checked once: a board every session asks.

    board = Checks(room)
    board.ask(key, arg)      # check the example of this scene (jobs.example_job), unless asked before
    board.answer(key)        # {"checking": True, "place": 2} while it waits or runs, then the Example's fields

A fresh scene's key is its recipe, so every student on that scene shares one check; a scene an
Execute changed has a key of its own.  Checks are background work on the room's queue: they wait
while any student's own action waits, and leave the students a slot (room.Queue).  `ahead(scene)`
checks a scene no student has opened yet (the next student's), when nothing else waits.
"""

import threading

from . import jobs


class Checks:
    def __init__(self, room):
        self.room, self.board, self.lock = room, {}, threading.Lock()
        self.closing = threading.Event()

    def ask(self, key, arg: dict) -> None:
        """Start the check of `key` (a background job) unless it was asked for before."""
        with self.lock:
            if key in self.board:
                return
            self.board[key] = {"checking": True}
        threading.Thread(target=self._check, args=(key, arg), daemon=True).start()

    def ahead(self, scene) -> None:
        """Check a fresh scene before any student opens it (the one the next student will get)."""
        self.ask((scene.key, "fresh"), {"scene": scene, "physics": None, "seed": scene.seed})

    def _check(self, key, arg):
        arg = {"checkpoints": self.room.checkpoints, **arg}
        try:
            with self.room.queue.turn(key, self.closing, background=True):
                answer = self.room.jobs.run(jobs.example_job, arg, stop=self.closing, background=True)
        except InterruptedError:
            answer = {"command": "", "checked": False, "why": "the check was stopped"}
        except Exception as e:  # the page says so; the room goes on
            answer = {"command": "", "checked": False, "why": f"no example: {str(e)[:200]}"}
        with self.lock:
            self.board[key] = answer

    def answer(self, key) -> dict | None:
        """The check's answer, or {"checking": True, "place": n} (n: its place among the checks waiting)."""
        if key is None:
            return None
        with self.lock:
            answer = dict(self.board.get(key) or {"checking": True})
        if answer.get("checking"):
            answer["place"] = self.room.queue.place(key, background=True)
        return answer

    def close(self) -> None:
        self.closing.set()
