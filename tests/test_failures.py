"""Every failure one clear line: each case as a careless user or an attacker meets it, the input,
the exit status (2, or 130 for an interrupt) and a word the message must hold; state of an earlier
run resumed only when its settings match; a cluster address checked within seconds; a classroom
no one can fill for good."""

import http.server
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import torch
from test_cli import ROOT, SCENE, in_process, refused

from toolkit.models.checkpoint import SHIPPED


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _checkpoint(tmp_path, name, content):
    path = tmp_path / name
    if isinstance(content, str):
        path.write_text(content)
    else:
        torch.save(content, path)
    return str(path)


def _nan_discriminator(tmp_path):
    ck = torch.load(os.path.join(SHIPPED, "discriminator.pt"), weights_only=True)
    ck["state_dict"] = {
        k: torch.full_like(v, float("nan")) if v.is_floating_point() else v for k, v in ck["state_dict"].items()
    }
    return _checkpoint(tmp_path, "nan.pt", ck)


def _scene_with(tmp_path, **changed):
    z = dict(np.load(SCENE, allow_pickle=False))
    z.update(changed(z) if callable(changed) else changed)
    np.savez(tmp_path / "odd.npz", **z)
    return str(tmp_path / "odd.npz")


def _cases(tmp_path):
    """(id, args, words): each refused in one line, exit 2, before any work."""
    text = _checkpoint(tmp_path, "notes.pt", "not a checkpoint\n")
    string_dict = _checkpoint(tmp_path, "string.pt", {"format": 2, "meta": {}, "state_dict": "weights"})
    no_meta = _checkpoint(tmp_path, "nometa.pt", {"format": 2, "state_dict": {"w": torch.zeros(2)}})
    z = dict(np.load(SCENE, allow_pickle=False))
    huge = _scene_with(tmp_path, points=z["points"] * 1e6)
    np.savez(tmp_path / "wide.npz", **{**z, "width": np.array(10**7)})
    plan = ("plan", "--scene", SCENE)
    return [
        ("a text file as f", (*plan, "--discriminator", text), ("not a checkpoint",)),
        ("a state dict that is a string", (*plan, "--discriminator", string_dict), ("not a toolkit checkpoint",)),
        ("a checkpoint without its meta", (*plan, "--discriminator", no_meta), ("its meta",)),
        ("weights all NaN", (*plan, "--discriminator", _nan_discriminator(tmp_path)), ("not numbers",)),
        ("points scaled by 1e6", ("plan", "--scene", huge), ("reaching", "10 m")),
        ("a 10^7-pixel camera", ("plan", "--scene", str(tmp_path / "wide.npz")), ("at most 4096",)),
        ("--execute on a saved scene", (*plan, "--execute"), ("give --seed",)),
        ("--scale without --object", ("plan", "--seed", "0", "--scale", "0.001"), ("--scale", "--object")),
        ("--scale nan", ("plan", "--seed", "0", "--object", "none.stl", "--scale", "nan"), ("no such file",)),
        ("a broadcast host", ("classroom", "--host", "255.255.255.255"), ("broadcast",)),
        (
            "a host not of this machine",
            ("classroom", "--host", "8.8.8.8", "--port", "8390"),
            ("not an address of this machine",),
        ),
        ("port 80", ("classroom", "--port", "80"), ("1024-65535", "need root")),
        ("port 99999", ("classroom", "--port", "99999"), ("1024-65535",)),
        ("an empty --out", ("exercise", "03", "--out", ""), ("empty text",)),
        ("check --out a file", ("check", "03", "--out", "/etc/passwd"), ("it is a file",)),
        ("check N and --all", ("check", "03", "--all", str(tmp_path)), ("give it alone",)),
        ("table2 --data a file", ("eval", "table2", "--data", "/etc/passwd"), ("is a file",)),
        ("a folder of meshes for fig4", ("eval", "fig4", "--objects", str(tmp_path)), ("holds no",)),
    ]


@pytest.mark.parametrize("case", range(18))
def test_each_bad_input_is_one_line_and_exit_2(case, tmp_path):
    what, args, words = _cases(tmp_path)[case]
    refused(in_process(*args), *words)


@pytest.mark.parametrize(
    "address",
    ["not an address", "tcp://", "http://127.0.0.1:8786", "tcp://[::1", "inproc://x", "tcp://127.0.0.1:99999"],
)
def test_a_cluster_address_that_is_not_one_is_said_so_at_once(address, tmp_path):
    t0 = time.time()
    refused(in_process("eval", "table1", "--scenes", "1", "--cluster", address, "--out", str(tmp_path)), "not a Dask")
    assert time.time() - t0 < 2 and not (tmp_path / "table1.log.jsonl").exists()


def _toolkit(*args, env=None, **kw):
    """`python -m toolkit ARGS` in a process of its own (quick mode, `env` added)."""
    env = dict(os.environ, TOOLKIT_QUICK="1", **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "toolkit", *args], capture_output=True, text=True, timeout=300, env=env, **kw
    )


def _http_server():
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, server.server_address[1]


@pytest.mark.parametrize("kind", ["an HTTP server", "a silent server", "nothing", "garbage in the environment"])
def test_a_cluster_address_that_answers_no_dask_is_one_line_within_seconds(kind, tmp_path):
    env, server, silent = {}, None, None
    if kind == "an HTTP server":
        server, port = _http_server()
    elif kind == "a silent server":
        silent = socket.socket()
        silent.bind(("127.0.0.1", 0))
        silent.listen(8)
        port = silent.getsockname()[1]
    else:
        port = _free_port()
    args = ("generate", "--scenes", "2", "--out", str(tmp_path / "d"))
    if kind == "garbage in the environment":
        env["DASK_SCHEDULER_ADDRESS"] = "garbage"
    else:
        args += ("--cluster", f"tcp://127.0.0.1:{port}")
    t0 = time.time()
    r = _toolkit(*args, env=env)
    try:
        refused(r, "Dask scheduler")
        assert r.stderr.count("\n") == 1 and time.time() - t0 < 25 and not (tmp_path / "d").exists()
    finally:
        if server is not None:
            server.shutdown()
        if silent is not None:
            silent.close()


def test_the_port_search_stops_at_65535_with_one_line(tmp_path):
    taken = []
    for p in range(65530, 65536):
        s = socket.socket()
        try:
            s.bind(("127.0.0.1", p))
            s.listen(1)
            taken.append(s)
        except OSError:
            s.close()
    try:
        refused(
            in_process("plan", "--scene", SCENE, "--step", "--port", "65530", "--out", str(tmp_path)), "no free port"
        )
    finally:
        for s in taken:
            s.close()


@pytest.mark.parametrize("seed", ["-3", "-1", "99999999999"])
def test_a_lesson_refuses_a_seed_outside_the_command_lines_range(seed, tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "lessons" / "03_predicates.py"),
            "--seed",
            seed,
            "--headless",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    assert r.returncode == 2 and "from 0 to 2147483647" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("meta", ["[1, 2]", "{}"])
def test_a_damaged_meta_json_is_named(meta, tmp_path):
    (tmp_path / "meta.json").write_text(meta)
    refused(in_process("inspect", str(tmp_path)), "meta.json", "--fresh")
    refused(in_process("generate", "--scenes", "2", "--out", str(tmp_path)), "meta.json", "--fresh")


def test_a_dataset_of_another_size_is_refused_and_fresh_starts_it_again(tmp_path):
    assert in_process("generate", "--scenes", "4", "--out", str(tmp_path)).returncode == 0
    refused(in_process("generate", "--scenes", "2", "--out", str(tmp_path)), "scenes 4 (asked: 2)", "--fresh")
    assert in_process("generate", "--scenes", "2", "--out", str(tmp_path), "--fresh").returncode == 0
    assert json.loads((tmp_path / "meta.json").read_text())["scenes"] == 2
    assert json.loads(in_process("inspect", str(tmp_path), "--json").stdout)["complete"]


def test_an_eval_log_of_another_run_is_refused_and_its_damaged_lines_done_again(tmp_path):
    args = ("eval", "table1", "--scenes", "1", "--preset", "full_lf100", "--out", str(tmp_path), "--json")
    first = in_process(*args)
    assert first.returncode == 0, first.stderr[-500:]
    log = tmp_path / "table1.log.jsonl"
    lines = log.read_text().splitlines()
    head, key = lines[0], json.loads(lines[1])["key"]
    log.write_bytes(
        (head + "\n" + '{"key":"zzz"}\n5\n' + json.dumps({"key": key, "row": {}}) + "\n").encode() + b"\xff\xfe\n"
    )
    again = in_process(*args)
    assert again.returncode == 0 and "damaged lines" in again.stderr
    assert json.loads(again.stdout)["variants"] == json.loads(first.stdout)["variants"]
    refused(in_process(*args[:-1], "--seed", "1", "--json"), "another run", "seed 0 (now 1)", "--fresh")
    assert in_process(*args, "--seed", "1", "--fresh").returncode == 0


def test_a_training_state_of_another_run_is_refused(tmp_path):
    data = tmp_path / "data"
    assert in_process("generate", "--scenes", "4", "--out", str(data), "--seed", "1").returncode == 0
    train = ("train", "discriminator", "--data", str(data), "--out", str(tmp_path / "ck"), "--steps", "3")
    assert in_process(*train, "--seed", "1").returncode == 0
    refused(in_process(*train, "--seed", "2"), "another run", "seed 1 (now 2)", "--fresh")
    assert in_process(*train, "--seed", "2", "--fresh").returncode == 0


def test_plan_saves_a_scene_that_scene_reads_back_and_step_json_keeps_stdout_json(tmp_path):
    assert in_process("plan", "--seed", "3", "--save", str(tmp_path / "s"), "--out", str(tmp_path)).returncode == 0
    r = _toolkit("plan", "--scene", str(tmp_path / "s"), "--step", "--json", "--out", str(tmp_path), input="")
    assert r.returncode == 0 and json.loads(r.stdout)["found"] in (True, False)
    assert "press Enter" in r.stderr or "standard input ended" in r.stderr


@pytest.mark.parametrize("signum, kind", [(signal.SIGINT, "generate"), (signal.SIGTERM, "eval")])
def test_an_interrupt_with_one_worker_is_exit_130_and_one_line(signum, kind, tmp_path):
    args = ["generate", "--scenes", "200"] if kind == "generate" else ["eval", "table1", "--scenes", "50"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "toolkit", *args, "--out", str(tmp_path)],
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    time.sleep(6)  # at work: 200 scenes take more than a minute
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    said = [re.sub(r"^.*%\|.*?\]", "", line).strip() for line in err.replace("\r", "\n").splitlines()]
    said = [line for line in said if line]  # the lines said, the progress bar's left out
    assert proc.returncode == 130 and "Traceback" not in err and said[-1] == "interrupted", err[-800:]


def test_the_live_viewers_channel_is_no_tcp_port(tmp_path):
    from toolkit.viewer import Viewer

    with Viewer(live=True, port=_free_port()) as v:
        web = int(v.url.split(":")[2].split("/")[0])
        listening = {
            int(line.split()[1].rsplit(":", 1)[1], 16)
            for line in open("/proc/net/tcp").read().splitlines()[1:]
            if line.split()[3] == "0A"
        }
        assert web in listening and web + 1000 not in listening
        assert v.socket.getsockopt_string(__import__("zmq").LAST_ENDPOINT).startswith("ipc://")


def test_a_full_classroom_takes_a_new_student_once_a_session_is_idle_past_its_limit():
    from toolkit.classroom.room import Full, Room

    room = Room(students=2, idle_minutes=0.03, joins_per_minute=3)  # 1.8 s idle ends a session
    try:
        room.session("student-aaaaaaaa"), room.session("student-bbbbbbbb")
        with pytest.raises(Full, match="full: 2 sessions"):
            room.session("student-cccccccc")
        t0 = time.time()
        while time.time() - t0 < 60 and room.sessions:
            time.sleep(0.3)
        assert len(room.sessions) == 0  # both ended once idle (and their first scenes done)
        room.session("student-cccccccc")
        with pytest.raises(Full, match="3 sessions this minute"):
            room.session("student-dddddddd")  # one address: three joins a minute here
    finally:
        room.close()
