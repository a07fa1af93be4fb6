"""The lessons' processes: each lesson runs as its own process, its output kept in its folder's
log.txt; a stopped `lessons` command stops every one still running (by its own process id).

    runs = LessonRuns()
    rc = runs.run([sys.executable, script, "--headless", "--out", folder], folder, env)
    runs.stop_all()
"""

import os
import subprocess


class LessonRuns:
    def __init__(self):
        self.running = set()  # the processes now running

    def run(self, cmd, folder, env=None) -> int:
        """Run one lesson (or the demo) into `folder`, its output kept in log.txt; its return code."""
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, "log.txt"), "w") as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
            self.running.add(proc)
            try:
                return proc.wait()
            except BaseException:  # stopped while waiting in this thread (the demo): the child stops too
                self.stop_all()
                raise
            finally:
                self.running.discard(proc)

    def stop_all(self) -> None:
        """Stop every lesson still running (SIGTERM, then SIGKILL after 10 s) and wait for each."""
        for proc in list(self.running):
            proc.terminate()
        for proc in list(self.running):
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
