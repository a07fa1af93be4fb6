"""What every planner evaluation (Table 1, Figure 4, Table 3) is run with: where it writes, its
seed, the models, whether f hides what a placed query would occlude, and its run log."""

import os
from dataclasses import dataclass

from .. import config as C
from ..models.checkpoint import load_models, model_paths
from ..world.tasks import make_task
from .runlog import open_log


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

    def models(self) -> tuple:
        return load_models(self.checkpoints, self.discriminator)

    def log(self, what, **more):
        """<out>/<what>.log.jsonl, kept only for the same settings (these and `more`), code and models."""
        settings = {"seed": self.seed, "support": self.support, "hide": self.hide, "layout": self.layout, **more}
        if self.object_set != C.OBJECT_SET:  # (a procedural run's log keeps the settings it had)
            settings["objects"] = self.object_set
        return open_log(self.out, what, settings, model_paths(self.checkpoints, self.discriminator), self.resume)

    def task(self, seed: int, **kw):
        """The task of `seed` in this evaluation's layout and object set."""
        return make_task(seed, layout=self.layout, object_set=self.object_set, **kw)

    def path(self, name: str) -> str:
        os.makedirs(self.out, exist_ok=True)
        return os.path.join(self.out, name)


def failure_kind(reason: str) -> str:
    """A failure's reason without its particulars (the planner's percentages, the motion's counts),
    so that the same failure counts once in a summary."""
    return reason.split(": of ")[0].split(" (the ")[0]
