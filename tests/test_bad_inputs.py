"""Bad input, as a careless user or an attacker types it: each case is refused before any work in
one line (exit 2) that says what is wrong, names the file where a file is at fault, and writes
nothing; damaged data is mended on resume; stopped commands stop their children."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from test_cli import SCENE, in_process, refused

BIG = str(10**30)
SIX = " then ".join(["put the mug left of the box"] * 6)


@pytest.mark.parametrize(
    "args, words",
    [
        (("eval", "table1", "--scenes", BIG), ("--scenes", "from 1 to 10000")),
        (("eval", "fig4", "--scenes", "10001"), ("--scenes", "from 1 to 10000")),
        (("eval", "table3", "--sets", BIG), ("--sets", "from 1 to 10000")),
        (("eval", "sequence", "--tasks", BIG), ("--tasks", "from 1 to 10000")),
        (("eval", "table2", "--examples", BIG), ("--examples", "from 1 to")),
        (("generate", "--scenes", str(10**12)), ("--scenes", "from 1 to 1000000")),
        (("generate", "--scenes", "3", "--workers", "999"), ("--workers", f"from 1 to {os.cpu_count()}")),
        (("generate", "--scenes", "3", "--seed", "-1"), ("--seed", "from 0 to 2147483647")),
        (("plan", "--seed", str(2**70)), ("--seed", "from 0 to 2147483647")),
        (("demo", "--headless", "--seed", "1.5"), ("--seed", "not a seed")),
        (("plan", "--scene", SCENE, "--command", "then"), ("has no step",)),
        (("plan", "--scene", SCENE, "--command", "then then then"), ("has no step",)),
        (("demo", "--headless", "--command", "; ; ;"), ("has no step",)),
        (("plan", "--scene", SCENE, "--command", "put the mug left of the box " * 20), ("at most 500",)),
        (("plan", "--scene", SCENE, "--command", SIX), ("6 steps", "at most 5")),
        (("plan", "--scene", SCENE, "--command", "put the rëd mug left of the box"), ("'rëd'",)),
        (("lessons", "--only", "99"), ("--only", "no lesson 99", "01 to")),
        (("classroom", "--host", "0.0.0.0"), ("every network",)),
        (("classroom", "--host", "::"), ("every network",)),
        (("classroom", "--host", "lab-laptop"), ("not an IP address",)),
        (("classroom", "--seed", "-4"), ("--seed", "from 0")),
    ],
)
def test_bad_counts_seeds_and_commands_are_refused_before_any_work(args, words, tmp_path):
    out = () if args[0] == "classroom" else ("--out", str(tmp_path / "out"))
    refused(in_process(*args, *out), *words)
    assert not (tmp_path / "out").exists()  # nothing written, not even a meta.json


@pytest.mark.parametrize(
    "text, words",
    [
        ("{}", ("does not hold a threshold",)),
        ("[1, 2]", ("does not hold a threshold",)),
        ('{"thresholds": {"left_of": "high"}}', ("does not hold a threshold",)),
        ("not json", ("not valid JSON",)),
        ('{"thresholds": {}}'.replace("{}", json.dumps(dict.fromkeys(range(10), 2.0))), ("threshold",)),
    ],
)
def test_a_bad_thresholds_file_is_named(text, words, tmp_path):
    from toolkit import config as C
    from toolkit.models import thresholds

    (tmp_path / thresholds.FILE).write_text(text)
    with pytest.raises(ValueError) as e:
        thresholds.load(str(tmp_path))
    assert str(tmp_path / thresholds.FILE) in str(e.value) and all(w in str(e.value) for w in words)
    (tmp_path / thresholds.FILE).write_text(json.dumps({"thresholds": dict.fromkeys(C.PREDICATES, 1.5)}))
    with pytest.raises(ValueError, match="outside 0 to 1"):
        thresholds.load(str(tmp_path))


def test_thresholds_without_a_relation_model_are_refused_before_generating(tmp_path):
    refused(in_process("train", "thresholds", "--out", str(tmp_path), "--val", str(tmp_path / "val")), "relation.pt")
    assert not (tmp_path / "val").exists()


def test_a_folder_that_is_not_a_dataset_is_never_written_into(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    refused(in_process("eval", "table2", "--data", str(tmp_path)), "not a dataset")
    refused(in_process("generate", "--scenes", "2", "--out", str(tmp_path)), "not a dataset")
    assert sorted(os.listdir(tmp_path)) == ["notes.txt"]


def test_a_shard_with_flipped_bytes_is_found_and_written_again_and_inspect_says_incomplete(tmp_path):
    d = tmp_path / "ds"
    assert in_process("generate", "--scenes", "2", "--out", str(d)).returncode == 0
    shard = d / "shard_00000.npz"
    good = bytearray(shard.read_bytes())
    bad = good.copy()
    bad[len(bad) // 2 : len(bad) // 2 + 8] = bytes(b ^ 0xFF for b in bad[len(bad) // 2 : len(bad) // 2 + 8])
    shard.write_bytes(bytes(bad))
    r = in_process("generate", "--scenes", "2", "--out", str(d))
    assert r.returncode == 0 and "damaged, written again" in r.stderr
    assert shard.read_bytes() == bytes(good)
    meta = json.loads((d / "meta.json").read_text())
    (d / "meta.json").write_text(json.dumps({**meta, "scenes": 5}))  # as a run stopped after 2 of 5 scenes
    r = in_process("inspect", str(d))
    assert r.returncode == 0 and "incomplete: 2 of the 5 scenes" in r.stderr
    assert json.loads(in_process("inspect", str(d), "--json").stdout)["complete"] is False


def test_a_truncated_training_state_is_named_with_the_way_out(tmp_path):
    d = tmp_path / "ds"
    assert in_process("generate", "--scenes", "2", "--out", str(d)).returncode == 0
    (tmp_path / "ck").mkdir()
    (tmp_path / "ck" / ".relation.state.pt").write_bytes(b"PK\x03\x04 cut short")
    r = in_process("train", "relation", "--data", str(d), "--out", str(tmp_path / "ck"), "--steps", "2")
    refused(r, ".relation.state.pt", "--fresh")


def _spawned(marker):
    """The process ids whose command line holds `marker`."""
    out = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if marker in open(f"/proc/{pid}/cmdline").read():
                out.append(int(pid))
        except OSError:
            continue
    return out


def _children(pid):
    """The process ids whose parent is `pid`."""
    out = []
    for child in filter(str.isdigit, os.listdir("/proc")):
        try:
            if int(open(f"/proc/{child}/stat").read().rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(child))
        except (OSError, IndexError, ValueError):
            continue
    return out


def _alive(pid):
    """Whether `pid` runs (a zombie, ended and not yet reaped, does not)."""
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _start(args, tmp_path):
    """The command as a process; its stderr goes to a file (a pipe nobody reads fills and stalls it)."""
    env = dict(os.environ, TOOLKIT_QUICK="1")
    err = open(tmp_path / "stderr.txt", "w+")
    return subprocess.Popen([sys.executable, "-m", "toolkit", *args], env=env, stderr=err, text=True)


def test_a_stopped_lessons_run_stops_its_lessons(tmp_path):
    proc = _start(["lessons", "--only", "08", "--no-demo", "--out", str(tmp_path)], tmp_path)
    t0 = time.time()
    while not _spawned(str(tmp_path / "08")) and time.time() - t0 < 60:
        time.sleep(0.2)
    assert _spawned(str(tmp_path / "08")), "the lesson did not start"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(30) == 130 and "Traceback" not in (tmp_path / "stderr.txt").read_text()
    assert not _spawned(str(tmp_path / "08"))


def test_a_killed_generate_leaves_no_worker_writing(tmp_path):
    out = tmp_path / "ds"
    proc = _start(["generate", "--scenes", "400", "--workers", "2", "--out", str(out)], tmp_path)
    t0 = time.time()
    while not list(out.glob("shard_*.npz")) and time.time() - t0 < 120:
        time.sleep(0.2)
    workers = _children(proc.pid)
    proc.kill()
    proc.wait()
    shards = sorted(out.glob("shard_*.npz"))
    t0 = time.time()  # a worker ends before its next scene, or (still starting, on a busy machine) its first
    while [w for w in workers if _alive(w)] and time.time() - t0 < 60:
        time.sleep(0.2)
    assert workers and not [w for w in workers if _alive(w)]
    time.sleep(1)
    assert sorted(out.glob("shard_*.npz")) == shards  # and no shard came after the command was killed


def test_idle_local_workers_end_with_their_killed_command(tmp_path):
    """A local worker, its one job done, waits for work that never comes; the command is killed while
    it handles the result. The worker (and multiprocessing's resource tracker) end too."""
    driver = (
        "import math, time\n"
        "from toolkit.fanout import Fanout, run_jobs\n"
        "keep = lambda name, value: (print(value, flush=True), time.sleep(600))\n"
        "run_jobs(math.factorial, {'one': 5}, Fanout(2), keep)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", driver], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "120"  # the job is done: its worker now waits idle
    workers = _children(proc.pid)
    proc.kill()
    proc.wait()
    t0 = time.time()
    while [w for w in workers if _alive(w)] and time.time() - t0 < 30:
        time.sleep(0.2)
    assert workers and not [w for w in workers if _alive(w)]
