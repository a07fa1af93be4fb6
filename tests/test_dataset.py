import json

import numpy as np
from test_cli import in_process as _cli

from toolkit.world import dataset


def test_generate_resume_and_inspect(tmp_path):
    out = tmp_path / "ds"
    r = _cli("generate", "--scenes", "6", "--out", str(out), "--seed", "4", "--workers", "2")
    assert r.returncode == 0, r.stderr
    shards = sorted(p.name for p in out.glob("shard_*.npz"))
    assert len(shards) == 2
    # a crash loses one shard: the rerun resumes and makes the same data
    first = np.load(out / shards[1])
    saved = {k: first[k] for k in first.files}
    (out / shards[1]).unlink()
    assert _cli("generate", "--scenes", "6", "--out", str(out), "--seed", "4").returncode == 0
    again = np.load(out / shards[1])
    assert set(again.files) == set(saved) and all(np.array_equal(again[k], saved[k]) for k in saved)
    r = _cli("inspect", str(out), "--json")
    info = json.loads(r.stdout)
    scenes = dataset.load(str(out))
    assert info["scenes"] == 6 == len(scenes)
    assert info["pairs"] == sum(len(s["pairs"]) for s in scenes) > 0
    assert set(info["prevalence"]) == set(dataset.C.PREDICATES)
    s = scenes[0]
    assert s["points"].dtype == np.float32 and len(s["labels"]) == len(s["points"])
    assert s["predicates"].shape == (len(s["pairs"]), 10)


def test_same_seed_same_shards(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    dataset.generate(str(a), 3, seed=9, progress=False)
    dataset.generate(str(b), 3, seed=9, workers=2, progress=False)
    za, zb = np.load(a / "shard_00000.npz"), np.load(b / "shard_00000.npz")
    assert za.files == zb.files and all(np.array_equal(za[k], zb[k]) for k in za.files)


def _main(*args):
    """The command line in this process: (exit code, stderr)."""
    import contextlib
    import io

    from toolkit.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(list(args))
        except SystemExit as e:
            rc = e.code
    return rc, err.getvalue()


def test_bad_arguments_give_clear_errors(tmp_path):
    for args, msg in [
        (("--scenes", "0", "--out", str(tmp_path / "x")), "must be from 1 to 1000000"),
        (("--scenes", "2", "--out", "/proc/nope/ds"), "cannot write"),
        (("--scenes", "2", "--out", str(tmp_path / "y"), "--families", "teapot"), "unknown object family"),
        (("--scenes", "2", "--out", str(tmp_path / "z"), "--families", "red_mug"), "held-out"),
    ]:
        rc, err = _main("generate", *args)
        assert rc == 2 and msg in err and "Traceback" not in err, err
    rc, err = _main("inspect", str(tmp_path / "missing"))
    assert rc == 2 and "no dataset folder" in err
