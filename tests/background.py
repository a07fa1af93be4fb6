"""Runs the tests share that take long, started once the session's tests are collected and carried
out one after another in the background while the other tests run.  A test asks for a run's result
and waits for it if it is not done.

    BACKGROUND.add("lessons", [sys.executable, "-m", "toolkit", "lessons", ...], env)
    BACKGROUND.start()
    rc, log = BACKGROUND.result("lessons")

A run's result is a file in SHARED (<name>.result.json), so that with pytest-xdist the controller
runs it once and every worker reads it (conftest.py hands each worker the controller's SHARED).
"""

import json
import os
import subprocess
import sys
import tempfile
import threading
import time

SHARED = LESSONS_SITE = LESSONS_RUN = None  # set by use_shared, below


def use_shared(folder: str) -> None:
    """The session's shared folder (a pytest-xdist worker takes the controller's): the runs' results
    and the lessons' pages, once the run "lessons" is done."""
    global SHARED, LESSONS_SITE, LESSONS_RUN
    SHARED, LESSONS_SITE = folder, os.path.join(folder, "lessons")
    LESSONS_RUN = [sys.executable, "-m", "toolkit", "lessons", "--out", LESSONS_SITE, "--jobs", "1", "--try-this"]


use_shared(tempfile.mkdtemp(prefix="toolkit-tests-"))
ONE_THREAD = dict(os.environ, TOOLKIT_QUICK="1", OMP_NUM_THREADS="1")  # a background run keeps to its one core


def _result_path(name: str) -> str:
    return os.path.join(SHARED, f"{name}.result.json")


def _started_path(name: str) -> str:
    return os.path.join(SHARED, f"{name}.started")


class Background:
    def __init__(self):
        self.queue, self.proc, self.stopped = [], None, False

    def add(self, name: str, cmd: list, env: dict) -> None:
        self.queue.append((name, cmd, env))
        open(_started_path(name), "w").close()  # a worker that finds this waits instead of running it

    def start(self) -> None:
        threading.Thread(target=self._work, daemon=True).start()

    def _work(self):
        for name, cmd, env in self.queue:
            _run(name, cmd, env, self)

    def result(self, name: str, cmd: list, env: dict, timeout: float = 1500) -> tuple:
        """(return code, output) of the run `name`: waited for where it was started (here or in the
        controller), else run now, here."""
        if not os.path.exists(_started_path(name)):
            open(_started_path(name), "w").close()
            _run(name, cmd, env, self)
        end = time.time() + timeout
        while not os.path.exists(_result_path(name)):
            if time.time() > end:
                raise TimeoutError(f"the background run {name!r} did not end in {timeout} s")
            time.sleep(0.5)
        with open(_result_path(name)) as fh:
            got = json.load(fh)
        return got["rc"], got["log"]

    def stop(self) -> None:
        """End the run in progress and start no other (the session is over)."""
        self.stopped = True
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def _run(name, cmd, env, owner):
    with tempfile.TemporaryFile("w+") as log:
        if owner.stopped:
            return
        owner.proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
        rc = owner.proc.wait()
        log.seek(0)
        tmp = _result_path(name) + ".tmp"
        with open(tmp, "w") as fh:
            json.dump({"rc": rc, "log": log.read()}, fh)
        os.replace(tmp, _result_path(name))


BACKGROUND = Background()
