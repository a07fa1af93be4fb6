"""python -m toolkit <command>: one command line for the whole toolkit.

Each command's options live in its module (data, train, evaluate, plan, demo, bench) beside the
code that turns them into explicit arguments for the chapters; nothing below the command line
sees the parsed options.  Every error reaches the user as one line and a non-zero exit.
"""

import argparse
import signal
import sys

from . import bench, classroom, data, demo, evaluate, lessons, plan, train

COMMANDS = (data, train, evaluate, plan, demo, lessons, classroom, bench)


def _terminate(signum, frame):
    """SIGTERM ends the command as Ctrl-C does: every `with` block closes (the viewer stops its server)."""
    raise KeyboardInterrupt


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m toolkit",
        description="Semantic placement toolkit (Paxton et al., "
        "CoRL 2021) in MuJoCo: data, training, planning, evaluation, benchmarks, the demo.",
    )
    sub = ap.add_subparsers(dest="command", required=True, metavar="command")
    for module in COMMANDS:
        module.add_commands(sub)
    return ap


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    before = signal.signal(signal.SIGTERM, _terminate)
    try:
        a.fn(a)
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        where = f" ({e.filename})" if getattr(e, "filename", None) else ""
        print(f"error: {e.strerror or e}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, before)
    return 0
