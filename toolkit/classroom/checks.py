"""The room's examples, each checked once: a board every session asks.

    board = Checks(room)
    board.ask(key, arg)      # check the example of this scene (jobs.example_job), unless asked before
    board.answer(key)        # {"checking": True, "place": 2} while it waits, then the Example's fields

A fresh scene's key is its recipe, so every student on that scene shares one check; a scene an
Execute changed has a key of its own.  The checks wait in one line, taken in this order: fresh
scenes a student looks at, then changed scenes a student looks at, then scenes no student has
opened yet (the next student's, `ahead`); a check no student looks at any more is dropped.  They
are background work on the room's queue: they wait while a student's own action waits, and leave
the students a slot (room.Queue).
"""

import threading

from . import jobs


class Checks:
    def __init__(self, room):
        self.room, self.board, self.pending = room, {}, []  # pending: [(key, arg, ahead)]
        self.changed, self.closing, self.dispatchers = threading.Condition(), threading.Event(), []

    def ask(self, key, arg: dict, ahead: bool = False) -> None:
        """Put the check of `key` in line, unless it was asked for before."""
        with self.changed:
            if key in self.board:
                return
            self.board[key] = {"checking": True}
            self.pending.append((key, arg, ahead))
            self.changed.notify_all()
            while len(self.dispatchers) < max(1, self.room.queue.slots - 1):
                self.dispatchers.append(threading.Thread(target=self._dispatch, daemon=True))
                self.dispatchers[-1].start()

    def ahead(self, scene) -> None:
        """Check a fresh scene before any student opens it (the one the next student will get)."""
        self.ask((scene.key, "fresh"), {"scene": scene, "physics": None, "seed": scene.seed}, ahead=True)

    def _rank(self, key, ahead: bool, wanted: set):
        if key in wanted:
            return 0 if key[-1] == "fresh" else 1
        return 2 if ahead else None

    def _ordered(self, wanted: set) -> list:
        """The line in the order it is taken (the caller holds the lock); unwanted checks dropped."""
        ranked = [(self._rank(k, ahead, wanted), n, (k, a, ahead)) for n, (k, a, ahead) in enumerate(self.pending)]
        for rank, _, (k, _, _) in ranked:
            if rank is None:
                self.board.pop(k, None)  # asked for again if a student comes back to it
        self.pending = [item for rank, _, item in sorted(r for r in ranked if r[0] is not None)]
        return self.pending

    def _dispatch(self):
        while not self.closing.is_set():
            wanted = self.room.wanted()  # asked before this board's lock: the room's is never taken inside it
            with self.changed:
                line = self._ordered(wanted)
                if not line:
                    self.changed.wait(0.5)
                    continue
                key, arg, _ = line.pop(0)
            self._check(key, arg)

    def _check(self, key, arg):
        arg = {"checkpoints": self.room.checkpoints, **arg}
        try:
            with self.room.queue.turn(key, self.closing, background=True):
                answer = self.room.jobs.run(jobs.example_job, arg, stop=self.closing, background=True)
        except InterruptedError:
            answer = {"command": "", "checked": False, "why": "the check was stopped"}
        except Exception as e:  # the page says so; the room goes on
            answer = {"command": "", "checked": False, "why": f"no example: {str(e)[:200]}"}
        with self.changed:
            self.board[key] = answer

    def answer(self, key) -> dict | None:
        """The check's answer, or {"checking": True, "place": n}: n the checks before it in line and
        itself (None once it runs)."""
        if key is None:
            return None
        with self.changed:
            answer = dict(self.board.get(key) or {"checking": True})
            keys = [k for k, _, _ in self.pending]
        if answer.get("checking"):
            answer["place"] = keys.index(key) + 1 if key in keys else None
        return answer

    def close(self) -> None:
        self.closing.set()
