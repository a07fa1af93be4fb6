"""Exercises: every starter fails its check, the toolkit's own function passes it (and runs in the
pipeline), a planted mistake fails with the message that names it, and the commands behave."""

import contextlib
import io
import re

import pytest

from toolkit.exercises import CATALOGUE, exercise, file_name

REFERENCES = {  # the toolkit's own function, passed as the student's
    "02": "from toolkit.world.sensing import backproject",
    "03": "from toolkit.exercises.ex03_left_of import reference as left_of",
    "04": "from toolkit.models.pointnet import farthest_point_sample",
    "05": "from toolkit.models.metrics import f1",
    "06": "from toolkit.models.networks import mdn_log_prob",
    "07": "from toolkit.models.batches import negative_shift",
    "08": "from toolkit.planning.planner import fit_gaussian",
    "08b": "from toolkit.world.transform import motion",
    "09": "from toolkit.planning.planner import eq1_cost",
    "10": "from toolkit.robot.hand import frame as grasp_frame",
}

MISTAKES = {  # a planted mistake in each, and the words of the message that names it
    "02": (
        "from toolkit.world import sensing\n"
        "def backproject(depth, cam):\n"
        "    import dataclasses, numpy as np\n"
        "    K = cam.K.copy(); K[1, 1] = -K[1, 1]  # the row sign dropped\n"
        "    return sensing.backproject(depth, dataclasses.replace(cam, K=K))\n",
        "upside down",
    ),
    "03": (
        "from toolkit.exercises.ex03_left_of import reference\n"
        "def left_of(lo_i, hi_i, c_i, lo_j, hi_j, c_j):\n"
        "    return reference(lo_j, hi_j, c_j, lo_i, hi_i, c_i)  # i and j swapped: right_of\n",
        "a sign error",
    ),
    "04": (
        "import torch\n"
        "def farthest_point_sample(xyz, m):\n"
        "    b, n, _ = xyz.shape\n"
        "    idx, dist = torch.zeros(b, m, dtype=torch.long), torch.full((b, n), float('inf'))\n"
        "    far, rows = torch.zeros(b, dtype=torch.long), torch.arange(b)  # starts at point 0\n"
        "    for i in range(m):\n"
        "        idx[:, i] = far\n"
        "        dist = torch.minimum(dist, ((xyz - xyz[rows, far][:, None]) ** 2).sum(-1))\n"
        "        far = dist.argmax(1)\n"
        "    return idx\n",
        "the first centre is the point farthest from the mean",
    ),
    "05": (
        "import numpy as np\ndef f1(pred, true):\n    return float(np.mean(pred == true))\n",
        "that is the accuracy",
    ),
    "06": (
        "import math, torch\n"
        "def mdn_log_prob(log_alpha, mu, log_sigma, delta):\n"
        "    r = delta.unsqueeze(1) - mu  # the yaw left unwrapped\n"
        "    comp = -0.5 * ((r / log_sigma.exp()) ** 2).sum(-1) - log_sigma.sum(-1) - 2 * math.log(2 * math.pi)\n"
        "    return torch.logsumexp(log_alpha + comp, -1)\n",
        "wrap the yaw residual",
    ),
    "07": (
        "import torch\n"
        "def negative_shift(gen):\n"
        "    u = torch.randn(3, generator=gen) * torch.tensor([1.0, 1.0, 0.0])\n"
        "    return u / u.norm() * (0.02 + 0.13 * torch.rand(1, generator=gen))\n",
        "z is never moved",
    ),
    "08": (
        "import torch\n"
        "from toolkit.planning.planner import SPREAD_FLOOR\n"
        "def fit_gaussian(elites):\n"
        "    mu = elites.mean(0)\n"
        "    return mu, (elites - mu).pow(2).mean(0).sqrt().clamp(min=torch.tensor(SPREAD_FLOOR))\n",
        "circular mean",
    ),
    "08b": (
        "from toolkit.world.transform import motion as m\n"
        "def motion(delta, o_i, o_j):\n"
        "    M = m(delta, o_i, o_j)\n"
        "    M[:3, :3] = M[:3, :3].T.copy()  # transposed\n"
        "    M[:3, 3] = o_j + delta[:3] - M[:3, :3] @ o_i\n"
        "    return M\n",
        "transposed",
    ),
    "09": (
        "def eq1_cost(f, goal_rho, lambda_f, lambda_rho):\n"
        "    return lambda_f * (1 - f).abs() + lambda_rho * (goal_rho - 1).pow(2).sum(1)\n",
        "squared the norm",
    ),
    "10": (
        "import numpy as np\n"
        "from toolkit.robot.hand import frame\n"
        "def grasp_frame(approach, closing, center):\n"
        "    X = frame(approach, closing, center)\n"
        "    X[:3, 0] *= -1  # x = z x y\n"
        "    return X\n",
        "left-handed",
    ),
}


def _run(*args):
    """The command line in this process (the scenes the checks build are made once): (exit, stdout, stderr)."""
    from toolkit.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def test_every_lesson_from_02_to_10_has_an_exercise_and_every_module_its_catalogue_entry():
    assert {c[2][:2] for c in CATALOGUE.values()} == {f"{k:02d}" for k in range(2, 11)}
    for n, (_, name, _, _) in CATALOGUE.items():
        assert (exercise(n).NUMBER, exercise(n).NAME) == (n, name)
    assert exercise("3") is exercise("03") and exercise("8b") is exercise("08b")


def test_the_list_is_one_line_an_exercise_number_first():
    rc, out, _ = _run("exercise", "--list")
    lines = out.splitlines()
    assert rc == 0 and [line.split()[0] for line in lines] == list(CATALOGUE)
    assert all(f"lesson {CATALOGUE[line.split()[0]][2]}" in line for line in lines)


@pytest.mark.parametrize("number", list(CATALOGUE))
def test_the_starter_fails_its_check_and_a_planted_mistake_is_named(number, tmp_path):
    rc, out, _ = _run("exercise", number, "--out", str(tmp_path))
    path = tmp_path / file_name(number)
    assert rc == 0 and out.strip() == str(path) and [p.name for p in tmp_path.iterdir()] == [path.name]
    assert "raise NotImplementedError" in path.read_text()
    rc, out, err = _run("check", number, "--file", str(path), "--out", str(tmp_path / "pages"))
    assert rc == 1 and "not written yet" in out and "Traceback" not in out + err
    code, words = MISTAKES[number]
    path.write_text(code)
    rc, out, err = _run("check", number, "--file", str(path), "--out", str(tmp_path / "pages"))
    assert rc == 1 and "FAILED" in out and words in out, out
    assert "Traceback" not in out + err


def test_a_starter_is_kept_without_force(tmp_path):
    assert _run("exercise", "05", "--out", str(tmp_path))[0] == 0
    (tmp_path / "ex05_f1.py").write_text("my work")
    rc, _, err = _run("exercise", "05", "--out", str(tmp_path))
    assert rc == 2 and "--force" in err and (tmp_path / "ex05_f1.py").read_text() == "my work"
    assert _run("exercise", "05", "--out", str(tmp_path), "--force")[0] == 0
    assert "NotImplementedError" in (tmp_path / "ex05_f1.py").read_text()


def test_a_students_exception_is_theirs_with_its_line(tmp_path):
    path = tmp_path / "ex05_f1.py"
    path.write_text("def f1(pred, true):\n    tp = (pred & true).sum()\n    return tp / 0.0 + undefined_name\n")
    rc, out, err = _run("check", "05", "--file", str(path))
    assert rc == 1 and "raised NameError" in out and "line 3 of ex05_f1.py" in out and "Traceback" not in out + err
    path.write_text("def f1(pred, true)\n    return 1\n")
    rc, out, _ = _run("check", "05", "--file", str(path))
    assert rc == 1 and "does not load" in out and "line 1" in out


def test_the_references_pass_and_check_all_gives_one_table(tmp_path):
    for n, line in REFERENCES.items():
        (tmp_path / file_name(n)).write_text(line + "  # noqa: F401\n")
    (tmp_path / file_name("05")).write_text(MISTAKES["05"][0])  # one that fails, for the table
    rc, out, err = _run("check", "--all", str(tmp_path), "--out", str(tmp_path / "pages"))
    assert rc == 1, err
    rows = {line.split()[0]: line for line in out.splitlines()[1:-1]}
    assert list(rows) == list(CATALOGUE) and out.splitlines()[-1] == f"{len(CATALOGUE) - 1} of {len(CATALOGUE)} passed"
    for n, row in rows.items():
        ex = exercise(n)
        passed, cases = row.split()[2], row.split()[4]
        if n == "05":
            assert passed != cases and "F1 is" in row, row  # the failing one, its first message beside it
            continue
        assert passed == cases, row
        if hasattr(ex, "pipeline"):
            assert "yours" in row or "your" in row, row  # the pipeline's comparison, the student's beside the toolkit's
    for n in ("03", "08"):  # the same part on the same seeds: the same plans, judged the same
        counts = re.search(r"toolkit (\d+) / (\d+), yours (\d+) / (\d+)", rows[n]).groups()
        assert counts[:2] == counts[2:], rows[n]
    assert (tmp_path / "pages" / "check_08.html").exists() and (tmp_path / "pages" / "check_03.html").exists()
