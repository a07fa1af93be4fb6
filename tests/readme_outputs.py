"""The JSON of every README command that prints it, at the quick sizes, for comparing two versions.

    python tests/readme_outputs.py out/before.json          # run here, write {command: output}
    python tests/readme_outputs.py --compare out/before.json out/after.json

Each `python -m toolkit ...` line of README.md whose command takes --json runs in a scratch folder
(checkpoints/ and scenes/ copied), in this process, with --json added and the quick sizes; timings,
machine figures and paths are left out of what is kept, so two versions that behave the same give
the same file, key by key.
"""

import argparse
import contextlib
import io
import json
import math
import os
import pathlib
import re
import shlex
import shutil
import sys
import tempfile

ROOT = pathlib.Path(__file__).parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's toolkit, wherever it is installed from
JSON_COMMANDS = ("eval", "plan", "bench")  # the commands that take --json
# timings, rates and their ratios (a benchmark's figures), the machine: they differ from run to run
SKIPPED = re.compile(
    r"(^|_)(s|ms|seconds|time|times|fps|per_s|rate|machine|wall|took|mb|memory)($|_)|_s$|_ms$|^workers_|^ratio"
)


def commands() -> list:
    """The README's commands that take --json, sized as tests/test_readme.py sizes them."""
    lines = [l.strip() for l in (ROOT / "README.md").read_text().splitlines()]
    out = []
    for cmd in [l for l in lines if l.startswith("python -m toolkit ") and l.split()[3] in JSON_COMMANDS]:
        cmd = re.sub(r"--tasks \d+", "--tasks 1", re.sub(r"--scenes \d+", "--scenes 1", cmd))
        out.append(re.sub(r"--students \d+", "--students 2", cmd))
    return out


def kept(value):
    """The output without what differs from run to run: timings, the machine, folders."""
    if isinstance(value, dict):
        return {k: kept(v) for k, v in value.items() if not SKIPPED.search(k.lower()) and k not in ("out", "path")}
    if isinstance(value, list):
        return [kept(v) for v in value]
    return round(value, 6) if isinstance(value, float) else value


def run(cmd: str, scratch: str) -> dict:
    from toolkit.cli import main
    from toolkit.sizes import quick

    args = shlex.split(cmd, comments=True)[3:]
    args = [*args, "--json"] if "--json" not in args else args
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(scratch)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(args, quick())
    finally:
        os.chdir(here)
    last = [l for l in out.getvalue().splitlines() if l.startswith("{")]
    return {
        "rc": rc,
        "json": kept(json.loads(last[-1])) if last else None,
        "error": err.getvalue()[-300:] if rc else "",
    }


def record(path: str) -> None:
    os.environ["TOOLKIT_QUICK"] = "1"  # for the processes a command starts
    scratch = tempfile.mkdtemp(prefix="readme-outputs-")
    for d in ("checkpoints", "scenes"):
        shutil.copytree(ROOT / d, os.path.join(scratch, d))
    outputs = {}
    for cmd in commands():
        print(cmd, file=sys.stderr, flush=True)
        outputs[cmd] = run(cmd, scratch)
    shutil.rmtree(scratch, ignore_errors=True)
    pathlib.Path(path).write_text(json.dumps(outputs, indent=1, sort_keys=True))


def differences(a, b, where="") -> list:
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{where}.{k}: only in {'the first' if k in a else 'the second'}" for k in set(a) ^ set(b)]
        return out + [d for k in sorted(set(a) & set(b)) for d in differences(a[k], b[k], f"{where}.{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for k, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{where}[{k}]")]
    same = a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))
    return [] if same else [f"{where}: {json.dumps(a)[:80]} != {json.dumps(b)[:80]}"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="where to write the outputs, or (with --compare) the two to compare")
    ap.add_argument("--compare", action="store_true")
    a = ap.parse_args()
    if not a.compare:
        record(a.files[0])
        return 0
    first, second = (kept(json.loads(pathlib.Path(f).read_text())) for f in a.files[:2])
    found = differences(first, second)
    print("\n".join(found) if found else f"the same: {len(first)} commands, key by key")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
