"""Checked argument types and output folders: bad input gets one clear line, before any work."""

import argparse
import os


def positive_int(text):
    """A whole number of at least 1 (scenes, examples, sets, workers, steps)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def segment_id(text):
    """An object's segment id (1, 2, ...; 0 is the kitchen itself)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a segment id") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n} is not an object: objects are segments 1, 2, ... (0 is the kitchen)")
    return n


def port(text):
    """A TCP port for the viewer's server (the next free one from here is used)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 1024 <= n <= 64535:
        raise argparse.ArgumentTypeError(f"{n} is outside 1024-64535 (the viewer uses it and the port 1000 above it)")
    return n


def writable_dir(path):
    """Make the output folder `path` now, or say in one line why it cannot be made."""
    try:
        os.makedirs(path, exist_ok=True)
    except FileExistsError:
        raise ValueError(f"cannot write to {path!r}: a file is in the way of that folder") from None
    except NotADirectoryError:
        raise ValueError(f"cannot write to {path!r}: a part of that path is a file, not a folder") from None
    except OSError as e:
        raise ValueError(f"cannot write to {path!r}: {e.strerror}") from None
    if not os.access(path, os.W_OK):
        raise ValueError(f"cannot write to {path!r}: permission denied")
    return path


def writable_file(path):
    """The folder of the output file `path` is made now (see writable_dir); a folder at `path` is refused."""
    if os.path.isdir(path):
        raise ValueError(f"cannot write the file {path!r}: it is a folder")
    writable_dir(os.path.dirname(os.path.abspath(path)))
    return path
