"""The command line: bad input gets one clear line and a non-zero exit, nothing is written when input is
refused, results depend on the seed and never on the clock, and no server outlives its command."""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).parent.parent
SCENE = str(ROOT / "scenes" / "kitchen_seed3.npz")


def toolkit(*args, cwd=None, timeout=600, **kw):
    env = dict(os.environ, TOOLKIT_QUICK="1")
    return subprocess.run(
        [sys.executable, "-m", "toolkit", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env,
        **kw,
    )


class Result:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def in_process(*args):
    """`python -m toolkit ARGS` run in this process (no start-up cost), its exit code and output."""
    import contextlib
    import io

    from toolkit.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(list(args))
        except SystemExit as e:  # argparse's own refusals
            rc = e.code
    return Result(rc, out.getvalue(), err.getvalue())


def refused(r, *words):
    """Exit 2, no traceback, and the last line of stderr says what is wrong."""
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    assert r.returncode == 2, (r.returncode, r.stdout[-800:], r.stderr[-800:])
    assert "Traceback" not in r.stderr, r.stderr
    assert all(w in last for w in words), last
    return last


@pytest.mark.parametrize(
    "args, words",
    [
        (("eval", "table1", "--scenes", "0"), ("--scenes", "from 1 to 10000")),
        (("eval", "table1", "--scenes", "-3"), ("--scenes", "from 1 to 10000")),
        (("eval", "fig4", "--scenes", "-3"), ("--scenes",)),
        (("bench", "plan", "--scenes", "-3"), ("--scenes",)),
        (("eval", "table2", "--examples", "-5"), ("--examples",)),
        (("eval", "table2", "--examples", "0"), ("--examples",)),
        (("eval", "table2", "--draws", "0"), ("--draws",)),
        (("eval", "table3", "--sets", "0"), ("--sets",)),
        (("eval", "table3", "--replans", "-1"), ("--replans", "from 0 to 100")),
        (("lessons", "--jobs", "0"), ("--jobs", "from 1 to")),
        (("demo", "--port", "70000"), ("--port", "outside")),
        (("demo", "--port", "0"), ("--port", "outside")),
        (("eval", "table1", "--preset", "full_lf100,nonsense"), ("unknown preset", "nonsense")),
        (("plan", "--scene", SCENE, "--query", "0"), ("--query", "kitchen")),
        (("plan", "--scene", SCENE, "--anchor", "0"), ("--anchor", "kitchen")),
        (("plan", "--scene", SCENE, "--query", "1", "--anchor", "1"), ("same object",)),
        (("plan", "--scene", SCENE, "--query", "42"), ("query 42", "segments")),
        (("plan", "--scene", SCENE, "--goal", ","), ("goal is empty",)),
        (("plan", "--scene", SCENE, "--goal", "next_to"), ("unknown predicate", "next_to")),
    ],
)
def test_bad_numbers_and_ids_are_refused_in_one_line(args, words, tmp_path):
    refused(in_process(*args, "--out", str(tmp_path / "out")), *words)
    assert not (tmp_path / "out").exists()  # nothing written


def _scene_files(tmp_path):
    good = dict(np.load(SCENE))
    files = {}
    (tmp_path / "truncated.npz").write_bytes(pathlib.Path(SCENE).read_bytes()[:2000])
    files["truncated.npz"] = "damaged"
    (tmp_path / "random.npz").write_bytes(np.random.default_rng(0).bytes(5000))
    files["random.npz"] = "not a scene"
    (tmp_path / "text.npz").write_text("points, labels\n1, 2\n")
    files["text.npz"] = "not a scene"
    np.savez(tmp_path / "no_camera.npz", **{k: v for k, v in good.items() if k != "cam_K"})
    files["no_camera.npz"] = "missing cam_K"
    np.savez(tmp_path / "labels.npz", **{**good, "labels": good["labels"][:-5]})
    files["labels.npz"] = "labels"
    bad = good["points"].copy()
    bad[np.flatnonzero(good["labels"] == int(good["query"]))[:3]] = np.nan
    np.savez(tmp_path / "nan.npz", **{**good, "points": bad})
    files["nan.npz"] = "NaN"
    np.savez(tmp_path / "shape.npz", **{**good, "cam_R": np.eye(4)})
    files["shape.npz"] = "cam_R"
    np.savez(tmp_path / "zero_camera.npz", **{**good, "cam_K": np.zeros((3, 3))})
    files["zero_camera.npz"] = "cam_K is not a camera matrix"
    np.savez(tmp_path / "skew.npz", **{**good, "cam_R": 2 * good["cam_R"]})
    files["skew.npz"] = "cam_R is not a rotation"
    return files


def test_bad_scene_files_are_named_and_refused(tmp_path):
    for name, words in _scene_files(tmp_path).items():
        last = refused(in_process("plan", "--scene", str(tmp_path / name), "--out", str(tmp_path / "o")), words)
        assert name in last and "allow_pickle" not in last
    refused(in_process("plan", "--scene", str(tmp_path / "absent.npz"), "--out", str(tmp_path / "o")), "not found")
    assert not (tmp_path / "o").exists()


def test_nan_clouds_and_empty_goals_are_clear_errors_in_the_library():
    from toolkit.models import load_models
    from toolkit.planning import Problem, find_placement, preset
    from toolkit.world import scene_file

    s = scene_file.load(SCENE)
    parts = preset("full_lf100", *load_models())
    pts = s.points.copy()
    pts[np.flatnonzero(s.labels == s.anchor)[0]] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        find_placement(Problem(pts, s.labels, s.query, [(s.goal, s.anchor)], s.camera), parts)
    with pytest.raises(ValueError, match="goal is empty"):
        find_placement(Problem(s.points, s.labels, s.query, [((), s.anchor)], s.camera), parts)


@pytest.mark.parametrize(
    "args",
    [
        ("plan", "--scene", SCENE),
        ("eval", "table1", "--scenes", "1"),
        ("demo", "--headless"),
        ("generate", "--scenes", "1"),
    ],
)
def test_outputs_under_a_file_are_refused_before_any_work(args, tmp_path):
    (tmp_path / "afile").write_text("x")
    t0 = time.time()
    refused(in_process(*args, "--out", str(tmp_path / "afile" / "out")), "cannot write", "afile")
    assert time.time() - t0 < 10  # refused before planning or simulating
    if args[0] == "plan":
        refused(in_process(*args, "--save", str(tmp_path / "afile" / "s.npz")), "cannot write")


def test_a_lesson_refuses_an_output_under_a_file(tmp_path):
    (tmp_path / "afile").write_text("x")
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "lessons" / "01_kitchen_world.py"),
            "--headless",
            "--out",
            str(tmp_path / "afile" / "o"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and "cannot write" in r.stderr


def test_shards_damaged_stale_or_without_meta_are_named(tmp_path):
    d = tmp_path / "ds"
    assert in_process("generate", "--scenes", "2", "--out", str(d)).returncode == 0
    shard = d / "shard_00000.npz"
    good = shard.read_bytes()
    shard.write_bytes(good[: len(good) // 3])
    last = refused(in_process("inspect", str(d)), "shard_00000.npz", "damaged")
    assert "generate" in last
    (d / ".tmp_shard_00007_999.npz").write_bytes(b"left by a stopped run")
    r = in_process("generate", "--scenes", "2", "--out", str(d))  # resuming checks the shards it keeps
    assert r.returncode == 0 and "damaged, written again" in r.stderr
    assert shard.read_bytes() == good and not (d / ".tmp_shard_00007_999.npz").exists()
    assert in_process("inspect", str(d), "--json").returncode == 0
    (d / "meta.json").write_text("")
    refused(in_process("generate", "--scenes", "2", "--out", str(d)), "meta.json", "not valid JSON")


def test_json_output_is_json_alone_and_the_first_demo_works(tmp_path):
    """The demo as a new user first runs it (a kitchen of YCB scans, seed 0): planned, picked and
    placed, its JSON alone on stdout."""
    r = toolkit("demo", "--headless", "--json", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr[-1500:]
    out = json.loads(r.stdout)  # stdout holds the JSON alone; the narration went to stderr
    assert {"planned", "grasped", "placed", "plans", "every_goal_holds", "moved_cm", "query"} <= set(out)
    assert "task:" in r.stderr
    assert out["plans"] >= 1 and out["planned"] and out["grasped"] and out["placed"], out
    r = toolkit("plan", "--scene", SCENE, "--json", "--out", str(tmp_path))
    assert r.returncode == 0 and json.loads(r.stdout)["found"] in (True, False)


def test_checkpoints_are_found_from_any_folder(tmp_path):
    r = toolkit("plan", "--scene", SCENE, "--json", "--out", str(tmp_path / "p"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-800:]
    r = toolkit(
        "plan", "--scene", SCENE, "--json", "--checkpoints", str(tmp_path / "nowhere"), "--out", str(tmp_path / "p")
    )
    refused(r, "not found", "nowhere")


def test_the_same_seed_plans_the_same_on_a_busy_machine(tmp_path):
    """`plan` twice on a saved scene, once alone and once beside two processes spinning on both
    cores: the same JSON."""
    args = ("plan", "--scene", SCENE, "--seed", "3", "--goal", "right_of", "--json")
    alone = toolkit(*args, "--out", str(tmp_path / "a"))
    spin = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        busy = toolkit(*args, "--out", str(tmp_path / "b"))
    finally:
        for p in spin:
            p.kill()
            p.wait()
    assert alone.returncode == busy.returncode == 0, busy.stderr[-800:]
    a, b = json.loads(alone.stdout), json.loads(busy.stdout)
    a.pop("page"), b.pop("page")
    assert a == b and a["found"]


def _listening(pid_ports):
    for p in pid_ports:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", p)) == 0:
                return True
    return False


def _live(cmd, tmp_path):
    """Start a live command with --step (waiting at its first Enter) and read the viewer's port."""
    proc = subprocess.Popen(
        cmd,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    port = None
    t0 = time.time()
    while time.time() - t0 < 300 and port is None:
        line = proc.stderr.readline()
        if "meshcat viewer: http://127.0.0.1:" in line:
            port = int(line.split("127.0.0.1:")[1].split("/")[0])
        assert line or proc.poll() is None, "the command ended before its viewer started"
    while "step 1:" not in line and proc.poll() is None:  # live and showing its first step
        line = proc.stderr.readline()
    assert port and _listening([port])
    return proc, port


@pytest.mark.parametrize("kind", ["lesson", "plan"])
def test_sigterm_leaves_no_listener(kind, tmp_path):
    cmd = (
        [sys.executable, str(ROOT / "lessons" / "03_predicates.py")]
        if kind == "lesson"
        else [sys.executable, "-m", "toolkit", "plan", "--scene", SCENE]
    )
    proc, port = _live(cmd + ["--step", "--port", "7450", "--out", str(tmp_path)], tmp_path)
    proc.send_signal(signal.SIGTERM)
    proc.wait(60)
    time.sleep(0.5)
    assert not _listening([port])
    if kind == "lesson":
        assert (tmp_path / "03_predicates.html").exists()  # stopped early, the page is still written


def test_a_killed_parent_takes_its_server_with_it(tmp_path):
    proc, port = _live(
        [
            sys.executable,
            str(ROOT / "lessons" / "01_kitchen_world.py"),
            "--step",
            "--port",
            "7470",
            "--out",
            str(tmp_path),
        ],
        tmp_path,
    )
    proc.kill()  # no handler runs: the server notices that its parent is gone
    proc.wait(30)
    t0 = time.time()
    while _listening([port]) and time.time() - t0 < 10:
        time.sleep(0.2)
    assert not _listening([port])


def test_step_with_standard_input_at_its_end_goes_on(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "lessons" / "01_kitchen_world.py"),
            "--step",
            "--port",
            "7490",
            "--out",
            str(tmp_path),
        ],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    assert r.returncode == 0 and "Traceback" not in r.stderr and "standard input ended" in r.stderr


def test_the_command_list_and_every_commands_help_answer_without_loading_the_chapters():
    """`--help`, a mistyped command and each command's `--help` load no model, simulator or mesh code."""
    from toolkit.cli import COMMANDS

    code = (
        "import contextlib, io, sys\nfrom toolkit.cli import main\n"
        f"for argv in [['--help'], ['nonsense']] + [[c, '--help'] for c in {list(COMMANDS)!r}]:\n"
        "    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()) as err:\n"
        "        try:\n            main(argv)\n        except SystemExit as e:\n            rc = e.code\n"
        "    print(rc, repr(out.getvalue() + err.getvalue()))\n"
        "print(sorted(m for m in ('torch', 'mujoco', 'trimesh', 'dm_control', 'meshcat', 'placo') if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    helped, mistyped, *commands, heavy = r.stdout.strip().splitlines()
    assert helped.startswith("0 ") and all(name in helped for name in COMMANDS), helped
    assert mistyped.startswith("2 ") and "invalid choice: 'nonsense'" in mistyped, mistyped
    for name, line in zip(COMMANDS, commands, strict=True):
        assert line.startswith("0 ") and f"python -m toolkit {name}" in line, line
    assert heavy == "[]", heavy


def test_help_texts_say_what_each_option_does():
    for cmd in (["demo"], ["plan"], ["eval", "table1"], ["bench", "plan"], ["generate"], ["train", "all"], ["lessons"]):
        r = in_process(*cmd, "--help")
        assert r.returncode == 0
        options = r.stdout.split("options:", 1)[1].split("\n")
        for n, line in enumerate(options):
            if line.startswith("  -") and "--help" not in line:
                described = line.split("  ", 2)[-1].strip() if len(line.strip().split()) > 2 else ""
                nxt = options[n + 1] if n + 1 < len(options) else ""
                assert described or nxt.startswith("        "), f"{cmd}: {line.strip()} has no help text"


def test_the_threads_a_command_takes_from_the_environment_are_checked(monkeypatch):
    import torch

    before = torch.get_num_threads()
    monkeypatch.setenv("TOOLKIT_THREADS", "none")
    refused(in_process("plan", "--scene", SCENE, "--goal", "nope"), "TOOLKIT_THREADS='none'", "whole number")
    monkeypatch.setenv("TOOLKIT_THREADS", "3")
    refused(in_process("plan", "--scene", SCENE, "--goal", "nope"), "unknown predicate")
    assert torch.get_num_threads() == 3
    torch.set_num_threads(before)
