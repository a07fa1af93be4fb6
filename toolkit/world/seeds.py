"""Every seed space of the toolkit, named once: which seeds build which scenes.

A *world seed* builds a kitchen (scene.random_world); a *task seed* picks a task (tasks.make_task,
goal_tasks) and the world seed under it.  Each space below is a range of its own, so no scene
trained on, tuned on, evaluated or timed is another's (tests/test_world.py checks them at the
project's sizes).

    training, test, validation scenes   dataset.generate(seed=DATA_*): scene s of a dataset is built
                                        from world seed default_rng([seed, s]).integers(2**31)
    evaluation tasks                    eval seed e owns task seeds e * EVAL_STRIDE + [0, EVAL_STRIDE):
                                        Table 1, the goals and the sequences from 0, Figure 4 from
                                        FIG4_TASKS, Table 3's trials from TABLE3_TRIALS
    the classifier's held-out clouds    task seeds CLASSIFIER_TASKS + k
    benchmarks                          task seeds BENCH_TASKS + k
    lessons, the demo, the classroom    the task seed they are given (--seed, default 0): seed s is
                                        eval seed 0's Table 1 task s, so a student sees what Table 1
                                        measures; lessons 05, 09, 11 and 12 draw from LESSON*_ of their own

Within a scene, a task or a plan, every further random number comes from a named stream of the
seed it belongs to (`rng(stream, seed, ...)`, STREAMS), and every further seed from a function
here (step_seed, replan_seed, rescore_seeds): nothing else in the toolkit invents a seed.
"""

import numpy as np

DATA_TRAIN, DATA_TEST, DATA_VAL = 1, 2, 3  # the datasets' seeds (README's generate commands)

TASK_WORLD = 10_000  # tasks.make_task(seed) builds world seed TASK_WORLD + seed ...
TASK_REDRAW = 1_000_000  # ... and each redraw (a query that is not seen well) TASK_REDRAW further on
GOAL_WORLD = 20_000  # goal_tasks' scene seed s builds world seed GOAL_WORLD + s

EVAL_STRIDE = 100_000  # the task seeds of one evaluation seed
FIG4_TASKS = 50_000  # Figure 4's tasks start here within an evaluation seed's stride
TABLE3_TRIALS = 70_000  # Table 3's trials start here ...
TABLE3_OBJECT = 100  # ... 100 apart for each held-out object ...
TABLE3_BOX = 50  # ... the large box's trials 50 further on
CLASSIFIER_TASKS = 900_000  # the category classifier's held-out clouds (train classifier)
BENCH_TASKS = 800_000  # bench plan's tasks and (through goal_world) its goals over two anchors
LESSON05_WORLDS = 5_000  # lesson 05's cluttered scenes with a stack: world seeds from 5_000 + --seed
LESSON09_TASKS = 20_000  # lesson 09's tasks: 20_000 + 100 --seed + k
LESSON11_TASKS = 30_000  # lesson 11's task: 30_000 + --seed
LESSON12_TASKS = 40_000  # lesson 12's tasks: 40_000 + 50 --seed + k


def dataset_world(seed: int, index: int) -> int:
    """The world seed of scene `index` of dataset `seed` (dataset.generate)."""
    return int(np.random.default_rng([seed, index]).integers(2**31))


def task_world(seed: int, redraw: int = 0) -> int:
    """The world seed of task seed `seed` (and of its redraw-th redraw)."""
    return TASK_WORLD + seed + TASK_REDRAW * redraw


def goal_world(scene_seed: int) -> int:
    """The world seed of goal_tasks' scene seed."""
    return GOAL_WORLD + scene_seed


def eval_task(eval_seed: int, k: int, start: int = 0) -> int:
    """The task seed of an evaluation's k-th task (Table 1, the goals, the sequences; Figure 4 with
    start=FIG4_TASKS)."""
    return eval_seed * EVAL_STRIDE + start + k


def table3_trial(set_seed: int, held_out_index: int, trial: int, big_box: bool) -> int:
    """The task seed of Table 3's trial: its trial set, the held-out object, the trial, the large box."""
    box = TABLE3_BOX if big_box else 0
    return set_seed * EVAL_STRIDE + TABLE3_TRIALS + TABLE3_OBJECT * held_out_index + trial + box


STREAMS = {  # a stream's name -> the numbers that follow the seed in its generator's key
    "layout": (),  # scene.random_world's t-th draw of a layout: [seed, t]
    "view noise": (1,),  # the sensor noise of a scene's first view (tasks, datasets, a user's object): [seed, 1]
    "scene record": (2,),  # a dataset scene's record: its subsampled clouds and its pairs
    "task": (77,),  # tasks.make_task's choice of objects, query, anchor and goal
    "goal task": (91,),  # goal_tasks' choice of objects, query, anchors and goals
    "step view": (5,),  # the sensor noise of step k's view in a sequence (robot.arrangement): [seed, 5, k]
    "view after an action": (9,),  # the classroom's view after an Execute, on its n-th page: [seed, 9, n]
}
STEP_STRIDE = 10  # step k of a sequence plans with seed * 10 + k ...
REPLAN_STRIDE = 1000  # ... its j-th plan again with that + 1000 j ...
RESCORE_PRIME = 7919  # ... and a plan's candidates are scored again with (seed + 1) * 7919 + k
GOAL_TRIES, SEQUENCE_OFFSET = 20, 7  # goal task s's t-th scene: seed 20 s + t; a sequence task's: 20 s + t + 7
JUDGE_STRIDE, JUDGE_OFFSET = 31, 100_003  # an evaluation judges task seed t's plan in contexts t * 31 + 100_003 + k


def rng(stream: str, seed: int, *more) -> np.random.Generator:
    """The generator of `stream` (a key of STREAMS) of `seed`, and of `more` (a try, a step, a page)."""
    return np.random.default_rng([int(seed), *STREAMS[stream], *(int(m) for m in more)])


def step_seed(seed: int, k: int) -> int:
    """The plan seed of step k of a sequence (its own draws, the same for the same seed)."""
    return seed * STEP_STRIDE + k


def replan_seed(seed: int, k: int) -> int:
    """The seed of the k-th plan made again where a plan gave the arm nothing to execute (k = 0: seed)."""
    return seed + REPLAN_STRIDE * k


def rescore_seeds(seed: int, n: int) -> list:
    """The seeds of the n fresh contexts a plan's best candidates are scored again in."""
    return [(seed + 1) * RESCORE_PRIME + k for k in range(n)]


def goal_scene(task_seed: int, t: int, sequence: bool = False) -> int:
    """The scene seed of goal task `task_seed`'s t-th try (t < GOAL_TRIES) at a scene it can use, or
    of a sequence task's (goal_tasks)."""
    return task_seed * GOAL_TRIES + t + (SEQUENCE_OFFSET if sequence else 0)


def judge_seeds(task_seed: int, n: int) -> list:
    """The seeds of the n contexts an evaluation judges a task's plan in (f and p_rho averaged over
    them), apart from the seeds the planner drew from."""
    return [task_seed * JUDGE_STRIDE + JUDGE_OFFSET + k for k in range(n)]
