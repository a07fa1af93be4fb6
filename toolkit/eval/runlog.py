"""An evaluation's rows, written one line at a time as they come (JSON lines), so a run that
stops (Ctrl-C, a crash, a full disk, the session ending) loses nothing, and the same command
run again picks up where it stopped.

The first line holds the run's settings and a fingerprint of what decides its results: the
toolkit's source files and the model files.  A log whose first line differs (other settings,
changed code, retrained models) is refused with the difference named (--fresh sets it aside as
<name>.old and starts afresh), so a resumed table never mixes rows from two setups.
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
    """rows[key] -> row for the items already done; add(key, row) appends one and flushes it.

    A log of another run (its first line differs: other settings, changed code, retrained models)
    is refused with the difference named, unless resume is False: it is then set aside as
    <name>.old and the run starts afresh.  A damaged line (cut short by a stop, not JSON, not a
    row) is left out, and its item done again."""

    def __init__(self, path, settings, resume=True):
        self.path = path
        head = json.loads(json.dumps({"settings": settings}))  # as it reads back (tuples as lists)
        self.rows, self.damaged = {}, 0
        if resume and os.path.exists(path):
            lines = _lines(path)
            was = _parse(lines[0]) if lines else None
            if lines and was != head:
                raise ValueError(
                    f"{path} holds the rows of another run: {_difference(was, head)}; --fresh starts it again"
                )
            for line in lines[1:]:
                item = _parse(line)
                if _is_row(item):
                    self.rows[item["key"]] = item["row"]
                else:
                    self.damaged += 1
        elif os.path.exists(path):
            os.replace(path, path + ".old")
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        tmp = path + ".part"
        with open(tmp, "w") as fh:  # the rows kept, without a line cut short
            fh.write(json.dumps(head) + "\n")
            for k, r in self.rows.items():
                fh.write(json.dumps({"key": k, "row": r}) + "\n")
        os.replace(tmp, path)
        self.resumed = len(self.rows)

    def __contains__(self, key):
        return str(key) in self.rows

    def __getitem__(self, key):
        return self.rows[str(key)]

    def add(self, key, row):
        key, row = str(key), json.loads(json.dumps(row, default=_plain))  # as it reads back on a resume
        self.rows[key] = row
        try:
            with open(self.path, "a") as fh:
                fh.write(json.dumps({"key": key, "row": row}) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as e:
            raise OSError(e.errno, e.strerror, self.path) from None  # the log named (a full disk, say)
        return row


def _lines(path) -> list:
    """The log's lines as text; a line that is not UTF-8 stays as a damaged one."""
    with open(path, "rb") as fh:
        return [line.decode("utf-8", errors="replace") for line in fh.read().splitlines()]


def _is_row(item) -> bool:
    return (
        isinstance(item, dict)
        and isinstance(item.get("key"), str)
        and isinstance(item.get("row"), (dict, list))  # a table's row: named fields or a tuple
        and bool(item["row"])
    )


def _difference(was, now) -> str:
    """The settings that differ between a log's first line and this run's, in words."""
    if not isinstance(was, dict) or not isinstance(was.get("settings"), dict):
        return "its first line is not a run's settings"
    old, new = was["settings"], now["settings"]
    keys = [k for k in dict.fromkeys([*old, *new]) if old.get(k) != new.get(k)]
    said = [
        "the toolkit's code or models changed since"
        if k == "fingerprint"
        else f"{k} {old.get(k)!r} (now {new.get(k)!r})"
        for k in keys
    ]
    return ", ".join(said)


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
    """The run's log, <out>/<what>.log.jsonl: rows already done are kept and skipped (RunLog: a log
    of other settings, code or models refused, unless resume is False)."""
    import sys

    log = RunLog(
        os.path.join(out, f"{what}.log.jsonl"),
        {"what": what, **settings, "fingerprint": fingerprint(model_files)},
        resume=resume,
    )
    if log.resumed:
        print(f"resuming: {log.resumed} rows already in {log.path} (--fresh to start afresh)", file=sys.stderr)
    if log.damaged:
        print(f"{log.damaged} damaged lines of {log.path} left out: their items are done again", file=sys.stderr)
    return log
