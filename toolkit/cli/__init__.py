"""python -m toolkit <command>: one command line for the whole toolkit.

Each command's options live in its module (data, train, evaluate, plan, demo, bench) beside the
code that turns them into explicit arguments for the chapters, and that module is imported only
when its command runs; it imports the chapters inside the functions that run the command, so
`--help` answers at once.  Nothing below the command line sees the parsed options.  Every error
reaches the user as one line and a non-zero exit.
"""

import argparse
import importlib
import signal
import sys

# each command, the module (in this package) that defines its options and runs it, and its line in
# --help; `python -m toolkit --help` and a mistyped command so answer without loading the chapters
COMMANDS = {
    "generate": ("data", "generate a dataset of random kitchen scenes"),
    "inspect": ("data", "summarise a dataset folder: scenes, pairs, how often each predicate holds"),
    "decompose": ("data", "cut the YCB scans into convex parts (CoACD), once, for MuJoCo's contacts"),
    "train": ("train", "train a model: relation, head, discriminator, thresholds, classifier, all"),
    "eval": ("evaluate", "evaluations: table1, table2, table3, fig4; ours: goals, sequence"),
    "plan": ("plan", "plan a placement on a task or a saved scene"),
    "demo": ("demo", "the main job: a kitchen task, sensed, planned, picked and placed, and shown"),
    "lessons": ("lessons", "run every lesson and the demo, and write a start page (index.html)"),
    "classroom": ("classroom", "a live page on 127.0.0.1: choose a scene, type a command, plan, execute"),
    "bench": ("bench", "benchmarks: datagen, pointnet, plan, classroom, cluster"),
    "exercise": ("exercises", "write an exercise's starter file (a piece of the method for a student to write)"),
    "check": ("exercises", "grade an exercise: cases against the toolkit's own, then in the pipeline"),
}


def _terminate(signum, frame):
    """SIGTERM ends the command as Ctrl-C does: every `with` block closes (the viewer stops its server)."""
    raise KeyboardInterrupt


def parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line: every command's options, or, given `command`, that command's alone (the
    others listed by name and help line)."""
    ap = argparse.ArgumentParser(
        prog="python -m toolkit",
        description="Semantic placement toolkit (Paxton et al., "
        "CoRL 2021) in MuJoCo: data, training, planning, evaluation, benchmarks, the demo.",
    )
    sub = ap.add_subparsers(dest="command", required=True, metavar="command")
    wanted = None if command is None else COMMANDS.get(command, ("",))[0]  # the module to load
    loaded = set()
    for name, (module, help_) in COMMANDS.items():
        if wanted is None or module == wanted:
            if module not in loaded:
                importlib.import_module(f".{module}", __name__).add_commands(sub)
                loaded.add(module)
        else:
            sub.add_parser(name, help=help_)
    return ap


JOB_COMMANDS = ("classroom",)  # commands that run their work as jobs here: torch's threads as a job's


def _threads(a) -> None:
    """torch's threads for this command, set once here: --threads where the command takes it, a job's
    where the command runs jobs in this process, else $TOOLKIT_THREADS or config.THREADS."""
    import os

    import torch

    from .. import config as C
    from ..fanout import JOB_THREADS
    from ..options import positive_int

    jobs = a.command in JOB_COMMANDS or (a.command == "bench" and getattr(a, "what", "") == "classroom")
    default = C.THREADS
    if os.environ.get("TOOLKIT_THREADS"):
        try:
            default = positive_int(os.environ["TOOLKIT_THREADS"])
        except argparse.ArgumentTypeError as e:
            raise ValueError(f"TOOLKIT_THREADS={os.environ['TOOLKIT_THREADS']!r}: {e}") from None
    torch.set_num_threads(getattr(a, "threads", None) or (JOB_THREADS if jobs else default))


def main(argv=None, sizes=None) -> int:
    """Run a command; sizes: the run's profile (default: sizes.chosen(), the environment's), handed to
    the command as `a.sizes`."""
    from ..sizes import chosen

    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((w for w in argv if not w.startswith("-")), None)
    a = parser(command or "").parse_args(argv)
    a.sizes = sizes or chosen()
    before = signal.signal(signal.SIGTERM, _terminate)
    try:
        _threads(a)
        rc = a.fn(a)  # a command may say its own exit status (check: 1 where an exercise fails)
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        out = getattr(a, "out", None)
        where = f" ({e.filename})" if getattr(e, "filename", None) else f" (writing under {out})" if out else ""
        print(f"error: {e.strerror or e}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, before)
    return rc if isinstance(rc, int) else 0
