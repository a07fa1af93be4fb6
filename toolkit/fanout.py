"""Fanning out independent jobs (a dataset shard, an evaluation task, a Table 3 trial): in this
process, on local worker processes, or on a Dask cluster, through one loop.

A job is a module-level function and its argument, which carries every setting the job needs
(seeds, layout, object set, model paths): a worker reads nothing from its own environment.  The
three ways differ only in the executor that runs `fn(arg)`:

    workers 1, no cluster   here, one job after another
    --workers N             N local processes (concurrent.futures)
    --cluster ADDRESS       the workers of a Dask scheduler (distributed's executor; a job whose
                            worker is lost is run again on another, as Dask does)

Results come back as each job finishes, and the caller writes each at once (a stopped run
resumes from what was written).  A job that raises is reported by its name and the run goes on.
"""

import concurrent.futures as cf
import logging
import multiprocessing as mp
import os
import sys
import threading
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass

CONNECT_TIMEOUT = "5s"  # our choice: how long to wait for a Dask scheduler before saying it cannot be reached
JOB_THREADS = 1  # our choice: torch's threads in every job, here or on any worker (a float sum's result can
# depend on how many threads share it, so the rows would not be the same everywhere); a worker a core


@dataclass(frozen=True)
class Fanout:
    workers: int = 1  # local worker processes (1: jobs run in this process)
    cluster: str | None = None  # a Dask scheduler's address, e.g. tcp://10.0.0.5:8786


def from_options(workers: int = 1, cluster: str | None = None) -> Fanout:
    """The fan-out of --workers and --cluster; without --cluster, $DASK_SCHEDULER_ADDRESS is used
    where it is set.  A cluster is checked now, before any work: one clear error where it cannot
    be reached."""
    address = cluster or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address and workers > 1:
        raise ValueError("--workers runs local processes and --cluster a Dask cluster's workers: give one of them")
    fan = Fanout(workers, address)
    if address:
        with _client(address) as client:
            if not client.scheduler_info().get("workers"):
                print(f"the Dask scheduler at {address} has no workers yet: jobs wait for one", file=sys.stderr)
    return fan


@contextmanager
def _client(address: str):
    from distributed import Client

    logging.getLogger("distributed").setLevel(logging.ERROR)  # a lost worker is handled; its logs are not ours
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise ValueError(
            f"cannot reach the Dask scheduler at {address!r} ({str(e).splitlines()[0][:120]}); start one with"
            " `dask scheduler`, or check --cluster / DASK_SCHEDULER_ADDRESS"
        ) from None
    try:
        yield client
    finally:
        client.close()


def run_guarded(fn, arg):
    """In the worker: (True, fn(arg)) on JOB_THREADS torch threads, or (False, why) where the job
    raised: its error and where."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(JOB_THREADS)
    try:
        return True, fn(arg)
    except Exception as e:  # a job's own failure is reported, and the run goes on
        where = traceback.extract_tb(e.__traceback__)[-1]
        return False, f"{type(e).__name__}: {e} ({os.path.basename(where.filename)}:{where.lineno})"
    finally:
        torch.set_num_threads(before)


PARENT_POLL_S = 0.5  # our choice: how often a local worker looks whether its command is still there


def _local_worker(parent: int):
    """A local worker's start: a watchdog thread ends the process once its command is gone (killed),
    whether the worker is running a job or waiting for one (an idle worker would wait forever)."""

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextmanager
def _executor(fan: Fanout):
    if fan.cluster:
        with _client(fan.cluster) as client:
            yield client.get_executor(pure=False)
    else:
        ctx = mp.get_context("spawn")
        with cf.ProcessPoolExecutor(fan.workers, ctx, _local_worker, (os.getpid(),)) as pool:
            yield pool


def _results(fn, jobs: dict, fan: Fanout):
    """(name, ok, value) for each job, in the order they finish."""
    if fan.workers == 1 and not fan.cluster:
        for name, arg in jobs.items():
            yield (name, *run_guarded(fn, arg))
        return
    with _executor(fan) as ex:
        futures = {ex.submit(run_guarded, fn, arg): name for name, arg in jobs.items()}
        for fut in cf.as_completed(futures):
            try:
                yield (futures[fut], *fut.result())
            except cf.process.BrokenProcessPool:
                raise
            except Exception as e:  # the executor's: e.g. a job lost with every worker it was given
                yield futures[fut], False, f"{type(e).__name__}: {str(e)[:300]} (on the cluster)"


def run_jobs(fn, jobs: dict, fan: Fanout, on_result) -> dict:
    """Run fn(arg) for every name -> arg of `jobs`; on_result(name, value) for each as it finishes
    (the caller writes it at once).  Returns {name: why} for the jobs that failed, each said on
    stderr as it comes."""
    failed = {}
    try:
        for name, ok, value in _results(fn, jobs, fan):
            if ok:
                on_result(name, value)
            else:
                failed[name] = value
                print(f"\n{name} failed: {value}", file=sys.stderr)
    except cf.process.BrokenProcessPool:
        raise RuntimeError(
            "a local worker process died (killed, or out of memory); run the same command again to resume"
        ) from None
    return failed
