"""A recorded Table 1 run, read back: lesson 09 shows the table from it instead of planning it.

    record = load_record("checkpoints/table1_run", presets)   # eval table1's run log
    table = table_of(record["rows"], presets)                  # each preset's four columns
    lo, hi = interval(share, n)                                # a share's 95% interval (Wilson's)
    parted_tasks(record, "full_lf100")                         # the tasks where the rows part, by rule

The record is `eval table1 --scenes 100 --out checkpoints/table1_run`: its run log (runlog.py),
one line per task and preset, and its first line the run's settings.
"""

import json
import math
import os

import numpy as np

from ..world import seeds
from .table1 import KEYS

Z95 = 1.959964  # the normal quantile of a two-sided 95% interval


def load_record(folder: str, presets: list) -> dict:
    """{"settings", "tasks": [task index, ...], "rows": {preset: [row, ...]}, "source"} of the tasks
    every preset has a row for, in the tasks' order."""
    path = os.path.join(folder, "table1.log.jsonl")
    if not os.path.exists(path):
        raise FileNotFoundError(
            f"no recorded Table 1 at {path}: make it with `python -m toolkit eval table1 --out {folder}`"
        )
    with open(path) as fh:
        lines = [json.loads(line) for line in fh.read().splitlines() if line.strip()]
    settings, rows = lines[0]["settings"], {d["key"]: d["row"] for d in lines[1:]}
    missing = [p for p in presets if not any(k.endswith(f"/{p}") for k in rows)]
    if missing:
        raise ValueError(f"the recorded Table 1 ({path}) has no rows of {', '.join(missing)}")
    tasks, out = [], {p: [] for p in presets}
    first = seeds.eval_task(settings["seed"], 0)
    for s in sorted({int(k.split("/")[0]) - first for k in rows}):
        seed = seeds.eval_task(settings["seed"], s)
        if not all(f"{seed}/{p}" in rows for p in presets):
            continue
        tasks.append(s)
        for p in presets:
            out[p].append(rows[f"{seed}/{p}"])
    return {"settings": settings, "tasks": tasks, "rows": out, "source": f"recorded in {os.path.relpath(path)}"}


def table_of(rows: dict, presets: list) -> dict:
    """{preset: {column: share of the tasks}} for Table 1's four columns."""
    return {p: {k: float(np.mean([r[k] for r in rows[p]])) for k in KEYS} for p in presets}


def interval(share: float, n: int) -> tuple:
    """Wilson's 95% interval of a share of n trials."""
    if n == 0:
        return 0.0, 1.0
    centre = (share + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(share * (1 - share) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def parted_tasks(record: dict, full: str) -> list:
    """[(why it was chosen, task index)]: the first task where `full` succeeds and stands (moved less
    than 5 cm) and another row does not succeed, and the first where every row fails."""
    out, rows = [], record["rows"]
    others = [p for p in rows if p != full]
    for n, s in enumerate(record["tasks"]):
        failed = [p for p in others if not rows[p][n]["successful"]]
        if full in rows and rows[full][n]["successful_and_stable"] and failed:
            out.append((f"{full} succeeds and stands, {', '.join(failed)} not", s))
            break
    every = [s for n, s in enumerate(record["tasks"]) if not any(rows[p][n]["successful"] for p in rows)]
    if every:
        out.append((f"every row fails (as on {len(every)} of the {len(record['tasks'])} tasks)", every[0]))
    return out


def plot_rows(table: dict, n: int, png: str) -> str:
    """The four columns as grouped bars, a bar per preset with its 95% interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(table)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    w = 0.8 / len(names)
    for i, p in enumerate(names):
        xs = np.arange(len(KEYS)) + (i - (len(names) - 1) / 2) * w
        shares = np.array([table[p][k] for k in KEYS])
        lo, hi = np.array([interval(v, n) for v in shares]).T
        ax.bar(xs, 100 * shares, w, yerr=100 * np.array([shares - lo, hi - shares]), capsize=2, label=p, color=f"C{i}")
    ax.set_xticks(np.arange(len(KEYS)), [k.replace("_", " ") for k in KEYS])
    ax.set_ylabel(f"% of {n} tasks"), ax.set_ylim(0, 105), ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=len(names), loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png
