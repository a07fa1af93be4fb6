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

A server that lives long (the classroom) runs one job at a time per caller thread through a
`JobService`: `run(fn, arg, on_message, stop)` returns fn(arg, channel), run here or on a Dask
worker by the same `run_guarded`; the channel carries the job's messages back as it runs (a
drawn page, the arm's newest frame) and the caller's stop flag to it.
"""

import concurrent.futures as cf
import logging
import multiprocessing as mp
import os
import sys
import threading
import time
import traceback
import uuid
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass

from .dask_address import cluster_address

CONNECT_TIMEOUT = "5s"  # our choice: how long to wait for a Dask scheduler before saying it cannot be reached
JOB_THREADS = 1  # our choice: torch's threads in every job, here or on any worker (a float sum's result can
# depend on how many threads share it, so the rows would not be the same everywhere); a worker a core


@dataclass(frozen=True)
class Fanout:
    workers: int = 1  # local worker processes (1: jobs run in this process)
    cluster: str | None = None  # a Dask scheduler's address, e.g. tcp://10.0.0.5:8786


def from_options(workers: int = 1, cluster: str | None = None) -> Fanout:
    """The fan-out of --workers and --cluster (cluster_address)."""
    if (cluster or os.environ.get("DASK_SCHEDULER_ADDRESS")) and workers > 1:
        raise ValueError("--workers runs local processes and --cluster a Dask cluster's workers: give one of them")
    return Fanout(workers, cluster_address(cluster))


@contextmanager
def _client(address: str):
    from distributed import Client

    for name in ("distributed", "tornado", "asyncio"):  # a lost worker or scheduler is handled here, in one line
        logging.getLogger(name).setLevel(logging.CRITICAL)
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


def run_guarded(fn, arg, threads: bool = True):
    """In the worker: (True, fn(arg)) on JOB_THREADS torch threads (threads=False: the caller's
    process set them once), or (False, why) where the job raised: its error and where."""
    import torch

    before = torch.get_num_threads()
    if threads:
        torch.set_num_threads(JOB_THREADS)
    try:
        return True, fn(arg)
    except Exception as e:  # a job's own failure is reported, and the run goes on
        where = traceback.extract_tb(e.__traceback__)[-1]
        return False, f"{type(e).__name__}: {e} ({os.path.basename(where.filename)}:{where.lineno})"
    finally:
        if threads:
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
            except BrokenProcessPool:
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
    except BrokenProcessPool:
        raise RuntimeError(
            "a local worker process died (killed, or out of memory); run the same command again to resume"
        ) from None
    return failed


CHANNEL_POLL_S = 0.03  # our choice: how often a caller collects a cluster job's messages ...
STOP_CHECK_S = 0.1  # ... and how often a job on a worker looks whether it was asked to stop


class LocalChannel:
    """A job's channel in the caller's own thread: messages go straight to on_message."""

    def __init__(self, on_message, stop: threading.Event):
        self.send, self._stop = on_message, stop

    def stopped(self) -> bool:
        return self._stop.is_set()


class ClusterChannel:
    """A job's channel on a Dask worker: a distributed Queue out, a distributed Event in (both named
    by the job; the Event is looked at no more often than every STOP_CHECK_S)."""

    def __init__(self, name: str):
        self.name, self._queue, self._event, self._seen, self._stopped = name, None, None, 0.0, False

    def __getstate__(self):
        return {"name": self.name}

    def __setstate__(self, state):
        self.__init__(state["name"])

    def send(self, message) -> None:
        from distributed import Queue

        self._queue = self._queue or Queue(f"{self.name}-out")
        self._queue.put(message)

    def stopped(self) -> bool:
        from distributed import Event

        if not self._stopped and time.monotonic() - self._seen >= STOP_CHECK_S:
            self._event = self._event or Event(f"{self.name}-stop")
            self._stopped, self._seen = self._event.is_set(), time.monotonic()
        return self._stopped


def _with_channel(job):
    fn, arg, channel = job
    return fn(arg, channel)


class QuietChannel:
    """The channel of a background job in a local worker process: its messages are dropped, and it
    is never asked to stop (it ends on its own; the service's close ends the process)."""

    def send(self, message) -> None:
        pass

    def stopped(self) -> bool:
        return False


class JobService:
    """Jobs for a long-lived server, here (cluster None) or on a Dask cluster (see the module's
    docstring).  Here, a background job (background=True) runs in a local worker process of its
    own, so that it never holds the server's interpreter while a caller's job runs."""

    def __init__(self, cluster: str | None = None):
        self.address, self.client, self.pool, self.lock = cluster, None, None, threading.Lock()
        if cluster:
            with _client(cluster):  # one clear error where the scheduler cannot be reached
                pass
            from distributed import Client

            self.client = Client(cluster, timeout=CONNECT_TIMEOUT, set_as_default=False)

    @property
    def slots(self) -> int:
        """How many jobs run at once: this machine's cores, or the cluster's worker threads."""
        if self.client is None:
            return os.cpu_count() or 1
        workers = self.client.scheduler_info().get("workers", {}).values()
        return max(1, sum(int(w.get("nthreads", 1)) for w in workers))

    def run(self, fn, arg, on_message=None, stop: threading.Event | None = None, background: bool = False):
        """fn(arg, channel) here or on a worker; on_message(m) for each message the job sends, in this
        thread; RuntimeError with the job's own error where it raised."""
        on_message, stop = on_message or (lambda m: None), stop or threading.Event()
        if self.client is None and background:
            ok, value = self._in_background(fn, arg, stop)
        elif self.client is None:
            ok, value = run_guarded(_with_channel, (fn, arg, LocalChannel(on_message, stop)), threads=False)
        else:
            ok, value = self._on_cluster(fn, arg, on_message, stop)
        if not ok:
            raise RuntimeError(value)
        return value

    def _on_cluster(self, fn, arg, on_message, stop):
        from distributed import Event, Queue

        name = f"toolkit-job-{uuid.uuid4().hex}"
        out, flag = Queue(f"{name}-out", client=self.client), Event(f"{name}-stop", client=self.client)
        future = self.client.submit(run_guarded, _with_channel, (fn, arg, ClusterChannel(name)), pure=False)
        try:
            while True:
                done = future.done()  # before the last collection: every message sent is then in the queue
                if stop.is_set() and not flag.is_set():
                    flag.set()
                for message in out.get(batch=True):
                    on_message(message)
                if done:
                    return future.result()
                time.sleep(CHANNEL_POLL_S)
        finally:
            future.release()
            out.close()  # the scheduler forgets the job's queue and its flag
            flag.clear()

    def _in_background(self, fn, arg, stop):
        with self.lock:
            if self.pool is None:
                ctx = mp.get_context("spawn")
                self.pool = cf.ProcessPoolExecutor(1, ctx, _local_worker, (os.getpid(),))
        future = self.pool.submit(run_guarded, _with_channel, (fn, arg, QuietChannel()))
        while True:
            try:
                return future.result(timeout=CHANNEL_POLL_S)
            except cf.TimeoutError:
                if stop.is_set() and future.cancel():
                    raise InterruptedError("stopped before it ran") from None
            except BrokenProcessPool:
                raise InterruptedError("the background worker ended") from None

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.pool is not None:
            processes = list((self.pool._processes or {}).values())
            self.pool.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                p.kill()  # a check still running ends with the server
            self.pool = None
