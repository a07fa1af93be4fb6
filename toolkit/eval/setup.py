"""What every planner evaluation (Table 1, Figure 4, Table 3) is run with: where it writes, its
seed, the models, whether f hides what a placed query would occlude, its run log, and where its
jobs run (toolkit.fanout: here, local processes or a Dask cluster)."""

import functools
import os
import sys
from dataclasses import dataclass, replace

from .. import config as C
from ..fanout import Fanout, run_jobs
from ..models.checkpoint import folder, load_models, model_paths
from ..world.tasks import make_task
from .runlog import fingerprint, open_log


@dataclass
class EvalSetup:
    out: str = "out/eval"  # the JSON, the plot and the run log go here
    seed: int = 0  # the evaluation's seed (its tasks' seeds derive from it)
    checkpoints: str | None = None  # None: $TOOLKIT_CHECKPOINTS or the shipped checkpoints/
    discriminator: str | None = None  # another discriminator file (a path, or a name in the folder)
    hide: bool = True  # f's region without what the placed query hides from the camera (world.occlusion)
    support: bool = False  # plan with pick and place's support check too (ours; not the paper's planner)
    resume: bool = True  # skip the rows already in <out>/<what>.log.jsonl
    layout: str = C.LAYOUT  # the tasks' scenes: "dense" (the paper's clutter) or "sparse" (world.layouts)
    object_set: str = C.OBJECT_SET  # the tasks' novel objects: "procedural" or "ycb" (world.object_sets)
    fan: Fanout = Fanout()  # where the jobs run: here (default), local worker processes or a Dask cluster
    queries: tuple = ()  # a user's own objects (ObjectSpecs, `--objects DIR`): each task's query, in turn
    expect: str | None = None  # in a job: the fingerprint of the driver's code and models (runlog.fingerprint)

    def models(self) -> tuple:
        return load_models(self.checkpoints, self.discriminator)

    def log(self, what, **more):
        """<out>/<what>.log.jsonl, kept only for the same settings (these and `more`), code and models."""
        settings = {"seed": self.seed, "support": self.support, "hide": self.hide, "layout": self.layout, **more}
        if self.object_set != C.OBJECT_SET:  # (a procedural run's log keeps the settings it had)
            settings["objects"] = self.object_set
        if self.queries:  # the user's objects by name and what they are made of (their parts and mass)
            settings["queries"] = [[q.name, _made_of(q)] for q in self.queries]
        return open_log(self.out, what, settings, model_paths(self.checkpoints, self.discriminator), self.resume)

    def run(self, fn, jobs: dict, log, desc: str, total: int) -> dict:
        """Each job where `fan` says: fn(setup, arg) -> {log key: row} for every name -> arg of
        `jobs`, each row written to `log` as it comes (`total` items in all, the rest already in
        the log).  Returns {name: why} for the jobs that failed (a rerun tries them again)."""
        from tqdm import tqdm

        sent = self.for_jobs()
        bar = tqdm(total=total, initial=total - len(jobs), desc=desc, file=sys.stderr)

        def arrived(name, rows):
            for key, row in rows.items():
                log.add(key, row)
            bar.update(1)

        failed = run_jobs(_job, {n: (fn, sent, a) for n, a in jobs.items()}, self.fan, arrived)
        bar.close()
        return failed

    def for_jobs(self) -> "EvalSetup":
        """This setup as a job receives it: the model files by absolute path, as this process finds
        them, and the fingerprint a worker's code and models must match."""
        rel, disc = (os.path.abspath(p) for p in model_paths(self.checkpoints, self.discriminator))
        sent = replace(self, checkpoints=os.path.abspath(folder(self.checkpoints)), discriminator=disc)
        return replace(sent, expect=fingerprint((rel, disc)))

    def task(self, seed: int, index: int = 0, **kw):
        """The task of `seed` in this evaluation's layout and object set; with the user's objects
        (`queries`), its query is the index-th of them (in turn), where the task's query stood, in the
        first of the task's layouts it is seen in (user_object.task_with)."""
        make = functools.partial(make_task, seed, layout=self.layout, object_set=self.object_set, **kw)
        if not self.queries:
            return make()
        from ..world.user_object import task_with

        return task_with(self.queries[index % len(self.queries)], lambda r: make(redraw=r))

    def path(self, name: str) -> str:
        os.makedirs(self.out, exist_ok=True)
        return os.path.join(self.out, name)


def _made_of(spec) -> str:
    """A short fingerprint of a user's object: its parts' vertices and its mass."""
    import hashlib

    import numpy as np

    h = hashlib.sha256(np.float64(spec.mass).tobytes())
    for part in spec.parts:
        h.update(np.round(np.asarray(part.vertices, float), 6).tobytes())
    return h.hexdigest()[:12]


def failed_lines(out: dict) -> list:
    """A line naming the jobs that failed and were left out of the result, where any did."""
    failed = out.get("failed_jobs") or {}
    return [f"left out, their jobs failed (a rerun tries them again): {', '.join(failed)}"] if failed else []


def failure_kind(reason: str) -> str:
    """A failure's reason without its particulars (the planner's percentages, the motion's counts),
    so that the same failure counts once in a summary."""
    return reason.split(": of ")[0].split(" (the ")[0]


@functools.cache
def _worker_fingerprint(files: tuple) -> str:
    return fingerprint(files)


def job_models(setup: EvalSetup) -> tuple:
    """In a job: the models, loaded once in each worker."""
    return _models(setup.checkpoints, setup.discriminator)


@functools.cache
def _models(checkpoints, discriminator):
    return load_models(checkpoints, discriminator)


@functools.cache
def job_ik():
    """In a job: the whole-arm IK (robot.ik), made once in each worker."""
    from ..robot.ik import IK

    return IK()


def _job(arg):
    """A job (toolkit.fanout): fn(setup, item), once the worker's code and models are checked to be the driver's."""
    fn, setup, item = arg
    files = model_paths(setup.checkpoints, setup.discriminator)
    for path in files:
        if not os.path.exists(path):
            raise RuntimeError(
                f"this worker has no model file {path}: a worker needs the checkpoints at the driver's path"
            )
    have = _worker_fingerprint(files)
    if setup.expect and have != setup.expect:
        raise RuntimeError(
            f"this worker's toolkit code or models differ from the driver's (fingerprint {have}, not"
            f" {setup.expect}): install the same checkout and checkpoints on every worker"
        )
    return fn(setup, item)
