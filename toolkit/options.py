"""Checked argument types and output folders for the command line and the lessons: bad input gets
one clear line, before any work."""

import argparse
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


def positive_int(text):
    """A whole number of at least 1 (scenes, examples, sets, workers, steps)."""
    return _whole(text, "a whole number", lambda n: n >= 1, lambda n: f"must be at least 1, not {n}")


def count(text):
    """A whole number of at least 0 (how many times to try again)."""
    return _whole(text, "a whole number", lambda n: n >= 0, lambda n: f"must be 0 or more, not {n}")


def segment_id(text):
    """An object's segment id (1, 2, ...; 0 is the kitchen itself)."""
    return _whole(
        text,
        "a segment id",
        lambda n: n >= 1,
        lambda n: f"{n} is not an object: objects are segments 1, 2, ... (0 is the kitchen)",
    )


def port(text):
    """A TCP port for the viewer's server (the next free one from here is used)."""
    return _whole(
        text,
        "a port number",
        lambda n: 1024 <= n <= 64535,
        lambda n: f"{n} is outside 1024-64535 (the viewer uses it and the port 1000 above it)",
    )


def writable_dir(path):
    """Check now, before any work, that the output folder `path` can be written (made where it is
    missing, by whoever writes into it), or say in one line why not.  Nothing is created here."""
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


def free_port(start: int) -> int:
    """The first port from `start` on (100 tried) that 127.0.0.1 can listen on."""
    for p in range(start, start + 100):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", p))
                return p
            except OSError:
                continue
    raise RuntimeError(f"no free port from {start}")
