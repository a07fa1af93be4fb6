"""How much work a command or a lesson does where its user names no size.

    sizes = chosen()                  # full(), or quick() where TOOLKIT_QUICK=1
    scenes = a.scenes or sizes.eval_scenes

`full()` gives the sizes the README's figures come from; `quick()` the small ones the tests run,
where a test checks behaviour, not statistics.  The profile is chosen once, at an entry point (the
command line's `main`, the lesson runner), and passed down; nothing below reads the environment.
Every size here is our choice (the paper gives none of them).
"""

import dataclasses
import os

from . import config as C


@dataclasses.dataclass(frozen=True)
class Sizes:
    name: str = "full"
    # ------------------------------------------------------------ datasets and training
    shard_scenes: int = 25  # scenes per shard file of a dataset
    train_steps: int | None = None  # a model's optimiser steps (None: the model's own, models.train)
    auc_examples: int = C.AUC_EXAMPLES  # held-out placements f's ROC AUC is measured on
    held_out_scenes: int = 200  # the held-out (Table 2) and validation (thresholds) scenes generated
    classifier_tasks: int = 60  # scenes of held-out objects sensed to grade the classifier
    # ------------------------------------------------------------ evaluations
    eval_scenes: int = 100  # eval table1, fig4, goals: tasks
    classifier_scenes: int = 60  # eval classifier: tasks
    sequence_tasks: int = 50  # eval sequence: tasks of each length
    sequence_lengths: tuple = (2, 3)  # eval sequence: commands a task
    table3_trials: int = 3  # eval table3: trials of each object in each setting
    table3_objects: int | None = None  # eval table3: queries of an object set (None: all)
    table3_own_objects: int | None = None  # eval table3 --objects DIR: the folder's meshes (None: all)
    # ------------------------------------------------------------ benchmarks
    bench_plan_scenes: int = 20  # bench plan: tasks
    bench_plan_goals: int = 10  # bench plan: tasks of two goals
    bench_datagen_scenes: int = 40  # bench datagen: scenes a run
    bench_cluster_scenes: int = 16  # bench cluster: scenes generated
    bench_cluster_tasks: int = 6  # bench cluster: Table 1 tasks
    bench_cluster_workers: tuple = (1, 2)  # bench cluster: each count of workers, local and on the cluster
    bench_pointnet_rounds: int = 7  # bench pointnet: alternating rounds of each scorer
    bench_classroom_scenes: int = 5  # bench classroom: scenes the student alone plans on
    bench_classroom_students: int | None = None  # bench classroom: at most this many at once (None: --students)
    bench_classroom_think: tuple = (5.0, 15.0)  # bench classroom: seconds a student in the crowd reads and types
    # before each click (drawn, seeded, in this range)
    # ------------------------------------------------------------ what lessons show
    wrong_pairs_shown: int = 12  # lesson 03: pairs where the rules and the truth differ
    pairs_shown: int = 8  # lesson 05: pairs stepped through
    touching_scenes: int = 8  # lesson 05: scenes of the touching figure
    fps_centres: int = 32  # lesson 04: farthest-point centres
    prior_samples: int = 400  # lesson 06: samples drawn of the prior
    score_grid: int = 21  # lesson 07: placements along each side of the grid f scores
    ablation_scenes: int | None = None  # lesson 09: at most this many of --scenes (None: all)


def full() -> Sizes:
    return Sizes()


def quick() -> Sizes:
    """Small enough that every command and lesson runs in seconds, large enough to take every branch."""
    return Sizes(
        name="quick",
        shard_scenes=4,
        train_steps=5,
        auc_examples=200,
        held_out_scenes=6,
        classifier_tasks=3,
        eval_scenes=5,
        classifier_scenes=3,
        sequence_tasks=2,
        sequence_lengths=(2,),
        table3_trials=1,
        table3_objects=1,
        table3_own_objects=2,
        bench_plan_scenes=3,
        bench_plan_goals=1,
        bench_datagen_scenes=4,
        bench_cluster_scenes=4,
        bench_cluster_tasks=2,
        bench_cluster_workers=(2,),
        bench_pointnet_rounds=2,
        bench_classroom_scenes=1,
        bench_classroom_students=2,
        bench_classroom_think=(0.5, 1.5),
        wrong_pairs_shown=3,
        pairs_shown=3,
        touching_scenes=2,
        fps_centres=16,
        prior_samples=100,
        score_grid=9,
        ablation_scenes=3,
    )


FULL = full()


def chosen(environ=os.environ) -> Sizes:
    """quick() where TOOLKIT_QUICK is set (to anything but 0), else full(): read at an entry point only."""
    return quick() if environ.get("TOOLKIT_QUICK", "") not in ("", "0") else full()
