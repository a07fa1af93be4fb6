"""Runs the tests share that take long, carried out one after another in the background while the
other tests run.  The session's processes (pytest-xdist's workers, or pytest alone) share one folder:
the first process whose collected tests need the runs starts them, and a test in any process asks
for a run's result there, waiting for it if it is not done.

    BACKGROUND.add("lessons", [sys.executable, "-m", "toolkit", "lessons", ...], env)
    rc, log = BACKGROUND.result("lessons")
"""

import os
import subprocess
import tempfile
import threading
import time

if "TOOLKIT_TEST_RUNS" not in os.environ:  # the session's first process: xdist's workers inherit the folder
    os.environ["TOOLKIT_TEST_RUNS"] = tempfile.mkdtemp(prefix="toolkit-tests-")
    os.environ["TOOLKIT_TEST_RUNS_OWNER"] = str(os.getpid())
RUNS = os.environ["TOOLKIT_TEST_RUNS"]
OWNS_RUNS = os.environ.get("TOOLKIT_TEST_RUNS_OWNER") == str(os.getpid())  # it removes the folder at the end


class Background:
    def __init__(self):
        self.queue, self.proc, self.thread = [], None, None
        self.stopped = False

    def add(self, name: str, cmd: list, env: dict) -> None:
        self.queue.append((name, cmd, env))

    def start(self) -> None:
        """Start the runs unless another of the session's processes has."""
        try:
            os.close(os.open(os.path.join(RUNS, "started"), os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            return
        self.thread = threading.Thread(target=self._work, daemon=True)
        self.thread.start()

    def _work(self):
        for name, cmd, env in self.queue:
            if self.stopped:
                return
            with open(os.path.join(RUNS, f"{name}.log"), "w") as log:
                self.proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
                rc = self.proc.wait()
            with open(os.path.join(RUNS, f"{name}.rc.part"), "w") as f:
                f.write(str(rc))
            os.replace(os.path.join(RUNS, f"{name}.rc.part"), os.path.join(RUNS, f"{name}.rc"))

    def result(self, name: str, timeout: float = 1500) -> tuple:
        """(return code, output) of the run `name`, waiting for it at most `timeout` seconds."""
        done, t0 = os.path.join(RUNS, f"{name}.rc"), time.monotonic()
        while not os.path.exists(done):
            if time.monotonic() - t0 > timeout:
                raise TimeoutError(f"the background run {name!r} did not end in {timeout} s")
            time.sleep(0.5)
        with open(done) as f, open(os.path.join(RUNS, f"{name}.log")) as log:
            return int(f.read()), log.read()

    def stop(self, wait: bool) -> None:
        """The session is over here: where `wait`, let the runs end (another process's tests may need
        them); else end the run in progress and start no other."""
        if self.thread is not None and wait:
            self.thread.join(timeout=1500)
        self.stopped = True
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


BACKGROUND = Background()
LESSONS_SITE = os.path.join(RUNS, "lessons")  # the lessons' pages, once the run "lessons" is done
# a background run keeps to its one core
ONE_THREAD = dict(os.environ, TOOLKIT_QUICK="1", OMP_NUM_THREADS="1")
