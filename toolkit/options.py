"""Checked argument types and output folders for the command line and the lessons: bad input gets
one clear line, before any work."""

import argparse
import errno
import math
import os
import socket


def _whole(text, what, ok, why):
    """int(text) when ok(n), else argparse's one-line refusal: `what` names the kind, why(n) the reason."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
    if not ok(n):
        raise argparse.ArgumentTypeError(why(n))
    return n


MAX_SEED = 2**31 - 1  # seeds 0 .. 2^31 - 1: every seed a 32-bit generator takes
MAX_SCENES = 10**6  # our choice: scenes one `generate` makes (about 40 GB, two days on 2 cores)
MAX_TASKS = 10**4  # our choice: tasks, scenes or trial sets of one evaluation (days on 2 cores)
MAX_COUNT = 10**7  # our choice: any other count (examples, draws, steps)


def _in_range(low, high, what):
    """The argparse type of a whole number from low to high, its range said when refused."""

    def check(text):
        return _whole(text, what, lambda n: low <= n <= high, lambda n: f"must be from {low} to {high}, not {n}")

    check.__name__ = what.replace(" ", "_")
    return check


seed = _in_range(0, MAX_SEED, "a seed")
scenes = _in_range(1, MAX_SCENES, "a number of scenes")
tasks = _in_range(1, MAX_TASKS, "a number of tasks")


def positive_int(text):
    """A whole number from 1 to MAX_COUNT (examples, draws, steps, threads)."""
    return _in_range(1, MAX_COUNT, "a whole number")(text)


def positive_float(text):
    """A finite number above 0 (seconds, gigabytes)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number above 0")
    return value


def workers(text):
    """Worker processes: from 1 to this machine's cores."""
    return _in_range(1, os.cpu_count() or 1, "a number of workers")(text)


def count(text):
    """A whole number from 0 to 100 (how many times to try again)."""
    return _in_range(0, 100, "a whole number")(text)


def segment_id(text):
    """An object's segment id (1, 2, ...; 0 is the kitchen itself)."""
    return _whole(
        text,
        "a segment id",
        lambda n: n >= 1,
        lambda n: f"{n} is not an object: objects are segments 1, 2, ... (0 is the kitchen)",
    )


def port(text):
    """A TCP port to serve a page on (the next free one from here is used)."""
    return _whole(
        text,
        "a port number",
        lambda n: 1024 <= n <= 65535,
        lambda n: f"{n} is outside 1024-65535 (ports below 1024 need root; the next free one from it is used)",
    )


def writable_dir(path):
    """Check now, before any work, that the output folder `path` can be written (made where it is
    missing, by whoever writes into it), or say in one line why not.  Nothing is created here."""
    if not str(path).strip():
        raise ValueError("the output folder is empty text: name a folder, e.g. --out out/mine")
    probe = os.path.abspath(path)
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        what = "it is a file" if probe == os.path.abspath(path) else f"{probe!r} is a file, not a folder"
        raise ValueError(f"cannot write to {path!r}: {what}")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write to {path!r}: permission denied in {probe!r}")
    return path


def writable_file(path):
    """Check that the output file `path` can be written (see writable_dir); a folder at `path` is refused."""
    if os.path.isdir(path):
        raise ValueError(f"cannot write the file {path!r}: it is a folder")
    writable_dir(os.path.dirname(os.path.abspath(path)))
    return path


def free_port(start: int, address: str = "127.0.0.1") -> int:
    """The first port from `start` on (100 tried, up to 65535) that `address` can listen on."""
    family = socket.AF_INET6 if ":" in address else socket.AF_INET
    last = min(start + 100, 65536)
    for p in range(start, last):
        with socket.socket(family) as s:
            try:
                s.bind((address, p))
                return p
            except PermissionError:
                raise ValueError(f"port {p}: listening below 1024 needs root; give --port 8080 or above") from None
            except OSError as e:
                if e.errno == errno.EADDRNOTAVAIL:
                    raise ValueError(f"{address} is not an address of this machine: serve on one of its own") from None
                continue
    raise ValueError(f"no free port on {address} from {start} to {last - 1}: give --port another start")
