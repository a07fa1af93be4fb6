"""Every `python -m toolkit ...` command in README.md runs (quick mode, small sizes, in a scratch folder)."""

import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).parent.parent
COMMANDS = [
    l.strip() for l in (ROOT / "README.md").read_text().splitlines() if l.strip().startswith("python -m toolkit")
]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "checkpoints", d / "checkpoints")
    shutil.copytree(ROOT / "scenes", d / "scenes")
    return d


def test_readme_has_the_commands():
    kinds = {" ".join(c.split()[3:5]) for c in COMMANDS}
    assert {
        "demo --out",
        "eval table2",
        "eval table1",
        "eval fig4",
        "eval table3",
        "bench datagen",
        "bench pointnet",
        "bench plan",
    } <= kinds | {" ".join(c.split()[3:4]) for c in COMMANDS}


@pytest.mark.parametrize("cmd", COMMANDS)
def test_readme_command_runs(cmd, scratch, monkeypatch, capsys):
    """Each command through the command line's own entry point, in this process (`python -m toolkit`
    calls the same function; test_cli starts it as a process)."""
    from toolkit import sizes
    from toolkit.cli import main

    small = "1" if " eval " in cmd else "2"  # an evaluation's tasks; a dataset's scenes (2: one to train, one to test)
    sized = re.sub(r"--tasks \d+", "--tasks 1", re.sub(r"--scenes \d+", f"--scenes {small}", cmd))
    sized = re.sub(r"--students \d+", "--students 2", sized)  # a class at once: two students
    args = shlex.split(sized, comments=True)  # a README line may end in a comment
    assert args[:3] == ["python", "-m", "toolkit"]
    monkeypatch.setenv("TOOLKIT_QUICK", "1")  # for the processes a command starts
    monkeypatch.chdir(scratch)
    rc = main(args[3:], sizes.quick())
    out, err = capsys.readouterr()
    assert rc == 0, out[-1500:] + err[-1500:]
    assert out.strip(), "a command should print its result"


def test_readme_python_snippet_runs(scratch):
    """The 'Swapping parts' example, as a user would paste it, plans with the parts it swapped in."""
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    code += (
        "\nassert isinstance(p.realism, parts.DiscriminatorScore) and isinstance(p.predicates, parts.RulePredicates)"
    )
    code += "\nprint(result.found, result.reason)\n"
    env = dict(os.environ, TOOLKIT_QUICK="1", PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", code], cwd=scratch, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-1500:] + r.stderr[-1500:]
    assert r.stdout.split()[0] in ("True", "False")
