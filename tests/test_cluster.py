"""Jobs on a Dask cluster (toolkit.fanout): a real scheduler and real worker processes on 127.0.0.1."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from unittest import mock

import numpy as np
import pytest
from test_cli import in_process

from toolkit.fanout import Fanout, run_jobs

DASK = os.path.join(os.path.dirname(sys.executable), "dask")
TABLE1 = ("eval", "table1", "--scenes", "4", "--preset", "full_lf100")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cli(*args, env=None):
    """`python -m toolkit ARGS` in a process of its own, `env` added to this one's."""
    env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "toolkit", *args], capture_output=True, text=True, timeout=600, env=env
    )


def _here(*args, env=None):
    """The same command in this process (no start-up cost), with `env` set while it runs."""
    with mock.patch.dict(os.environ, env or {}):
        return in_process(*args)


class Cluster:
    """A scheduler and its workers, each a process of its own; stop() ends every one."""

    def __init__(self, tmp):
        self.address, self.tmp, self.procs = f"tcp://127.0.0.1:{_free_port()}", tmp, []
        port = self.address.rsplit(":", 1)[1]
        self._start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard")

    def _start(self, name, *args):
        log = open(os.path.join(self.tmp, f"{name}.log"), "w")
        self.procs.append(subprocess.Popen([DASK, *args], stdout=log, stderr=log, start_new_session=True))
        return self.procs[-1]

    def add_worker(self, name):
        """A worker without a nanny (killing it loses it for good), one job at a time."""
        args = ("worker", self.address, "--name", name, "--nthreads", "1", "--no-nanny", "--no-dashboard")
        proc = self._start(name, *args, "--host", "127.0.0.1")
        self.wait_for(lambda c: name in self.workers(c))
        return proc

    @staticmethod
    def workers(client) -> dict:
        """name -> address of the workers the scheduler has."""
        return {w["name"]: a for a, w in client.scheduler_info()["workers"].items()}

    def wait_for(self, ok, timeout=120):
        """Until ok(client) holds."""
        from distributed import Client

        end = time.time() + timeout
        with Client(self.address, timeout="30s", set_as_default=False) as c:
            while time.time() < end:
                if ok(c):
                    return
                time.sleep(0.1)
        raise AssertionError("the cluster did not get there in time")

    def stop(self):
        for p in reversed(self.procs):  # the workers, then the scheduler
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                try:
                    p.wait(30)
                except subprocess.TimeoutExpired:
                    pass
        for p in self.procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(10)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(str(tmp_path_factory.mktemp("dask")))
    try:
        c.add_worker("w1"), c.add_worker("w2")
        yield c
    finally:
        c.stop()
    assert all(p.poll() is not None for p in c.procs)  # every process this module started is gone


@pytest.fixture(scope="module")
def local_table1(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    r = _here(*TABLE1, "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    return out


def _rows(folder, what="table1"):
    """The run log's rows, key -> row, timing aside."""
    with open(os.path.join(folder, f"{what}.log.jsonl")) as fh:
        lines = [json.loads(line) for line in fh.read().splitlines()[1:]]
    return {d["key"]: {k: v for k, v in d["row"].items() if k != "seconds"} for d in lines}


def _table(folder):
    with open(os.path.join(folder, "table1.json")) as fh:
        out = json.load(fh)
    return {k: out[k] for k in ("variants", "with_pose", "by_anchor", "rows")}


def test_generate_on_the_cluster_writes_the_local_shards(cluster, tmp_path):
    local, remote = tmp_path / "local", tmp_path / "remote"
    assert _here("generate", "--scenes", "6", "--out", str(local)).returncode == 0
    r = _here("generate", "--scenes", "6", "--out", str(remote), "--cluster", cluster.address)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in local.glob("shard_*.npz"))
    assert len(names) == 2 and names == sorted(p.name for p in remote.glob("shard_*.npz"))
    for n in names:
        a, b = np.load(local / n), np.load(remote / n)
        assert a.files == b.files and all(np.array_equal(a[k], b[k]) for k in a.files)


def test_table1_on_the_cluster_equals_the_local_run(cluster, local_table1, tmp_path):
    r = _here(*TABLE1, "--out", str(tmp_path), "--json", env={"DASK_SCHEDULER_ADDRESS": cluster.address})
    assert r.returncode == 0, r.stderr
    assert len(_rows(tmp_path)) == 8 and _rows(tmp_path) == _rows(local_table1)
    assert _table(tmp_path) == _table(local_table1)


def test_a_killed_worker_gives_the_same_table(cluster, local_table1, tmp_path):
    victim = cluster.add_worker("victim")
    run = subprocess.Popen(
        [sys.executable, "-m", "toolkit", *TABLE1, "--out", str(tmp_path), "--cluster", cluster.address],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    cluster.wait_for(lambda c: c.processing().get(cluster.workers(c).get("victim")))
    victim.kill()  # mid-job: the scheduler gives its job to another worker
    _, err = run.communicate(timeout=600)
    assert run.returncode == 0, err
    assert victim.wait(10) is not None
    assert _rows(tmp_path) == _rows(local_table1) and _table(tmp_path) == _table(local_table1)


def test_an_unreachable_cluster_is_one_line_before_any_work(tmp_path):
    out = tmp_path / "never"
    r = _cli(
        "generate",
        "--scenes",
        "2",
        "--out",
        str(out),
        env={"DASK_SCHEDULER_ADDRESS": f"tcp://127.0.0.1:{_free_port()}"},
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "no Dask scheduler answers at" in r.stderr and not out.exists()


def _half(n):
    if n == 3:
        raise ValueError("three is not a job")
    return n / 2


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_job_is_named_and_the_others_done(workers):
    done = {}
    failed = run_jobs(_half, {f"job {n}": n for n in range(5)}, Fanout(workers), done.__setitem__)
    assert done == {f"job {n}": n / 2 for n in (0, 1, 2, 4)}
    assert list(failed) == ["job 3"] and failed["job 3"].startswith("ValueError: three is not a job (test_cluster.py:")


def _classroom_plan(service):
    """A classroom scene made and a command planned as jobs of `service`: the names and the first plan."""
    from toolkit.classroom import jobs, worlds

    scene = worlds.Scene(1, "counter", "ycb")
    made = service.run(jobs.scene_job, {"scene": scene, "checkpoints": None})
    seen = made["seen"]
    arg = {"scene": scene, "physics": made["physics"], "obs": made["obs"], "seen": seen, "seed": 1}
    arg.update(checkpoints=None, preset="full_lf100", discriminator="discriminator.pt")
    arg["command"] = f"put the {seen[0].name} left of the {seen[1].name}"
    pages = []
    planned = service.run(jobs.plan_job, arg, lambda m: pages.append(m[0]))
    return [p.name for p in seen], planned, pages


def test_the_classroom_plans_the_same_on_a_worker_as_in_the_server(cluster):
    import torch

    from toolkit.fanout import JOB_THREADS, JobService

    before = torch.get_num_threads()
    torch.set_num_threads(JOB_THREADS)  # as `classroom` runs its jobs here
    try:
        here = _classroom_plan(JobService())
    finally:
        torch.set_num_threads(before)
    remote = JobService(cluster.address)
    try:
        there = _classroom_plan(remote)
    finally:
        remote.close()
    assert here[0] == there[0] and here[2] == there[2] == ["page"]  # the names; the first iteration's page came back
    a, b = here[1]["first"], there[1]["first"]
    assert here[1]["found"] and np.array_equal(a.delta, b.delta) and a.cost == b.cost


def test_bench_classroom_with_thirty_students_runs_on_the_cluster(cluster):
    r = _cli("bench", "classroom", "--students", "30", "--cluster", cluster.address, "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["cluster"] == cluster.address and out["students"] == 2  # quick mode: a small crowd
    assert out["slots"] == 2 and out["first_iteration_s_median"] > 0 and out["students_first_iteration_s_p90"] > 0
    assert out["execute_fps"] > 0 and out["students_planned"] >= 1 and "machine" in out


def test_a_classroom_whose_cluster_cannot_be_reached_says_so_at_start(tmp_path):
    r = _cli("classroom", "--cluster", f"tcp://127.0.0.1:{_free_port()}")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "no Dask scheduler answers at" in r.stderr
