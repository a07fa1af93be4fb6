"""An evaluation's rows, written one line at a time as they come (JSON lines), so a run that
stops (Ctrl-C, a crash, a full disk, the session ending) loses nothing, and the same command
run again picks up where it stopped.

The first line holds the run's settings and a fingerprint of what decides its results: the
toolkit's source files and the model files.  A log whose first line differs (other settings,
changed code, retrained models) is set aside as <name>.old and the run starts afresh, so a
resumed table never mixes rows from two setups.
"""

import glob
import hashlib
import json
import os


def fingerprint(files):
    """sha256 over the toolkit's .py sources (every chapter) and the given files (model checkpoints)."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    h = hashlib.sha256()
    sources = sorted(glob.glob(os.path.join(package, "**", "*.py"), recursive=True))
    for path in sources + list(files):
        h.update((os.path.relpath(path, package) if path in sources else os.path.basename(path)).encode())
        with open(path, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:16]


class RunLog:
    """rows[key] -> row for the items already done; add(key, row) appends one and flushes it."""

    def __init__(self, path, settings, resume=True):
        self.path = path
        head = json.loads(json.dumps({"settings": settings}))  # as it reads back (tuples as lists)
        self.rows = {}
        if resume and os.path.exists(path):
            with open(path) as fh:
                lines = fh.read().splitlines()
            if lines and _parse(lines[0]) == head:
                for line in lines[1:]:
                    item = _parse(line)
                    if item is not None:  # a line cut short by the stop is dropped
                        self.rows[item["key"]] = item["row"]
            else:
                os.replace(path, path + ".old")
        elif os.path.exists(path):
            os.replace(path, path + ".old")
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        with open(path, "w") as fh:  # the rows kept, without a line cut short
            fh.write(json.dumps(head) + "\n")
            for k, r in self.rows.items():
                fh.write(json.dumps({"key": k, "row": r}) + "\n")
        self.resumed = len(self.rows)

    def __contains__(self, key):
        return str(key) in self.rows

    def __getitem__(self, key):
        return self.rows[str(key)]

    def add(self, key, row):
        key, row = str(key), json.loads(json.dumps(row, default=_plain))  # as it reads back on a resume
        self.rows[key] = row
        with open(self.path, "a") as fh:
            fh.write(json.dumps({"key": key, "row": row}) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        return row


def _plain(x):
    """numpy scalars (np.bool_, np.float64 ...) as Python ones."""
    if hasattr(x, "item"):
        return x.item()
    raise TypeError(f"{type(x).__name__} is not JSON serialisable")


def _parse(line):
    try:
        return json.loads(line)
    except json.JSONDecodeError:
        return None


def open_log(out, what, settings, model_files, resume=True):
    """The run's log, <out>/<what>.log.jsonl: rows already done are kept and skipped, unless
    resume is False or the settings, the toolkit's code or the model files have changed."""
    import sys

    log = RunLog(
        os.path.join(out, f"{what}.log.jsonl"),
        {"what": what, **settings, "fingerprint": fingerprint(model_files)},
        resume=resume,
    )
    if log.resumed:
        print(f"resuming: {log.resumed} rows already in {log.path} (--no-resume to start afresh)", file=sys.stderr)
    return log
