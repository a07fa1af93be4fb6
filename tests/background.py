"""Runs the tests share that take long, started once the tests are collected and carried out one
after another in the background while the other tests run.  A test asks for a run's result and
waits for it if it is not done.  With pytest-xdist (`-n 2`) the workers share one run: the first
worker to claim it starts it, and every worker reads its result from the shared folder.

    BACKGROUND.add("lessons", [sys.executable, "-m", "toolkit", "lessons", ...], env)
    BACKGROUND.start()                 # in the process that claimed the runs (claim())
    rc, log = BACKGROUND.result("lessons")
"""

import json
import os
import subprocess
import tempfile
import threading
import time

SHARED_ENV = "TOOLKIT_TEST_SHARED"  # the folder the pytest processes of one session share


def shared_folder() -> str:
    """The session's shared folder: made by the first pytest process (the xdist controller, or the
    only process) and handed to the workers through the environment."""
    if not os.environ.get(SHARED_ENV):
        os.environ[SHARED_ENV] = tempfile.mkdtemp(prefix="toolkit-tests-")
    return os.environ[SHARED_ENV]


class Background:
    def __init__(self):
        self.queue, self.proc, self.thread = [], None, None
        self.stopped = False

    def add(self, name: str, cmd: list, env: dict) -> None:
        self.queue.append((name, cmd, env))

    def claim(self) -> bool:
        """Whether this process is the one to run the queued runs (the first to ask, of all workers)."""
        try:
            os.close(os.open(os.path.join(shared_folder(), "background.claimed"), os.O_CREAT | os.O_EXCL))
            return True
        except FileExistsError:
            return False

    def start(self) -> None:
        self.thread = threading.Thread(target=self._work, daemon=True)
        self.thread.start()

    def _work(self):
        for name, cmd, env in self.queue:
            with tempfile.TemporaryFile("w+") as log:
                if self.stopped:
                    return
                self.proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
                rc = self.proc.wait()
                log.seek(0)
                path = _result_path(name)
                with open(path + ".tmp", "w") as fh:
                    json.dump({"rc": rc, "log": log.read()}, fh)
                os.replace(path + ".tmp", path)

    def result(self, name: str, timeout: float = 1500) -> tuple:
        """(return code, output) of the run `name`, waiting for it at most `timeout` seconds."""
        path, t0 = _result_path(name), time.monotonic()
        while not os.path.exists(path):
            if time.monotonic() - t0 > timeout:
                raise TimeoutError(f"the background run {name!r} did not end in {timeout} s")
            time.sleep(0.5)
        with open(path) as fh:
            got = json.load(fh)
        return got["rc"], got["log"]

    def finish(self, interrupted: bool) -> None:
        """At the end of this process's tests: let the run in progress end (another worker may wait
        for it), or end it at once when the session was interrupted."""
        if self.thread is None:
            return
        if interrupted:
            self.stopped = True
            if self.proc is not None and self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
        self.thread.join(timeout=1500)


def _result_path(name: str) -> str:
    return os.path.join(shared_folder(), f"{name}.result.json")


BACKGROUND = Background()
LESSONS_SITE = os.path.join(shared_folder(), "lessons")  # the lessons' pages, once the run "lessons" is done
ONE_THREAD = dict(os.environ, TOOLKIT_QUICK="1", OMP_NUM_THREADS="1")  # a background run keeps to its one core
