"""`bench cluster`: the Dask scheduler's cost.  Scenes a second (generate) and Table 1 tasks a
second (full_lf100, each task judged and its ground-truth pose search run), with 1 and 2 workers:
local processes (--workers) and a local Dask cluster's workers (--cluster), the same jobs.

The cluster is started first and its workers warmed (the toolkit imported, the models loaded),
as a lab's running cluster is; the local processes start with each run, as --workers does.  Every
job runs on one torch thread (fanout.JOB_THREADS), here as on the workers."""

import tempfile
import time

from .. import config as C
from ..fanout import Fanout
from ..planning.settings import DEFAULT_PRESET
from ..sizes import FULL
from .setup import EvalSetup

BENCH_SHARD = 4  # our choice: scenes a shard in this benchmark, so that 2 workers share 16 scenes evenly
# as README's workers run: without Dask's sampling profiler (it takes the GIL every 10 ms; about 9% of a Table 1 task)
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


def _warm(_):
    from ..models.checkpoint import load_models
    from ..world import dataset  # noqa: F401

    load_models()
    return True


def _timed(job) -> float:
    t = time.perf_counter()
    job()
    return time.perf_counter() - t


def _runs(scenes: int, tasks: int, fan: Fanout) -> dict:
    from ..world import dataset
    from .table1 import table1

    with tempfile.TemporaryDirectory() as d:
        gen = _timed(
            lambda: dataset.generate(
                f"{d}/data", scenes, 123, fan.workers, progress=False, shard_scenes=BENCH_SHARD, cluster=fan.cluster
            )
        )
        t1 = _timed(lambda: table1(EvalSetup(f"{d}/eval", fan=fan), tasks, (DEFAULT_PRESET,)))
    return {"scenes_per_s": scenes / gen, "table1_tasks_per_s": tasks / t1}


def bench_cluster(scenes: int = 16, tasks: int = 6, workers: tuple = FULL.bench_cluster_workers) -> dict:
    """Each figure for each count of `workers`, local and on a local Dask cluster, and cluster / local."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)  # the local cluster's start and stop
    out = {"objects": C.OBJECT_SET, "scenes": scenes, "tasks": tasks, "shard_scenes": BENCH_SHARD}
    out["workers"] = list(workers)
    for w in workers:
        out[f"local_{w}"] = _runs(scenes, tasks, Fanout(w))
        with (
            dask.config.set(WORKER_CONFIG),
            LocalCluster(
                n_workers=w, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            client.run(_warm, None)
            out[f"cluster_{w}"] = _runs(scenes, tasks, Fanout(1, cluster.scheduler_address))
        out[f"ratio_{w}"] = {k: out[f"cluster_{w}"][k] / v for k, v in out[f"local_{w}"].items()}
    return out


def format_bench_cluster(res: dict) -> str:
    lines = [
        f"cluster ({res['objects']} objects; {res['scenes']} scenes in shards of {res['shard_scenes']},"
        f" {res['tasks']} Table 1 tasks of full_lf100):"
    ]
    for w in res["workers"]:
        lo, cl, r = res[f"local_{w}"], res[f"cluster_{w}"], res[f"ratio_{w}"]
        lines.append(
            f"  {w} worker{'s' if w > 1 else ''}: {lo['scenes_per_s']:.2f} scenes/s local, {cl['scenes_per_s']:.2f} on"
            f" the cluster ({r['scenes_per_s']:.2f}x); {lo['table1_tasks_per_s']:.3f} tasks/s local,"
            f" {cl['table1_tasks_per_s']:.3f} on the cluster ({r['table1_tasks_per_s']:.2f}x)"
        )
    return "\n".join(lines)
