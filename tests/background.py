"""Runs the tests share that take long, started once the session's tests are collected and carried
out one after another in the background while the other tests run (a test suite is mostly one busy
core: these take the other).  A test asks for a run's result and waits for it if it is not done.

    BACKGROUND.add("lessons", [sys.executable, "-m", "toolkit", "lessons", ...], env)
    rc, log = BACKGROUND.result("lessons")
"""

import os
import subprocess
import tempfile
import threading


class Background:
    def __init__(self):
        self.queue, self.results, self.proc = [], {}, None
        self.done = threading.Condition()
        self.stopped = False

    def add(self, name: str, cmd: list, env: dict) -> None:
        self.queue.append((name, cmd, env))

    def start(self) -> None:
        threading.Thread(target=self._work, daemon=True).start()

    def _work(self):
        for name, cmd, env in self.queue:
            with tempfile.TemporaryFile("w+") as log:
                if self.stopped:
                    return
                self.proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
                rc = self.proc.wait()
                log.seek(0)
                with self.done:
                    self.results[name] = (rc, log.read())
                    self.done.notify_all()

    def result(self, name: str, timeout: float = 1500) -> tuple:
        """(return code, output) of the run `name`, waiting for it at most `timeout` seconds."""
        with self.done:
            if not self.done.wait_for(lambda: name in self.results, timeout):
                raise TimeoutError(f"the background run {name!r} did not end in {timeout} s")
            return self.results[name]

    def stop(self) -> None:
        """End the run in progress and start no other (the session is over)."""
        self.stopped = True
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


BACKGROUND = Background()
LESSONS_SITE = tempfile.mkdtemp(prefix="toolkit-lessons-")  # the lessons' pages, once the run "lessons" is done
# a background run keeps to its one core
ONE_THREAD = dict(os.environ, TOOLKIT_QUICK="1", OMP_NUM_THREADS="1")
