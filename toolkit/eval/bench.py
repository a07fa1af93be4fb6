"""Benchmarks that print their figures: datagen (the others have modules of their own), and the machine's
reference timings every benchmark reports beside its figures."""

import os
import platform
import tempfile
import time

import numpy as np

from .. import config as C

REFERENCE_SIZE = 256  # our choice: the reference work: 200 float32 products of 256 x 256 matrices on 2 threads ...
REFERENCE_PRODUCTS = 200
REFERENCE_LOOP = 1_000_000  # ... and a pure-Python loop of a million additions
REFERENCE_REPEATS = 5  # ... each the median of 5 runs


def bench_datagen(scenes: int = 40, object_set: str = C.OBJECT_SET) -> dict:
    """Scenes (made, settled, sensed and labelled) per second for 1 and 2 workers (fresh folders,
    same seed), of the object set's objects (generate's)."""
    from ..world import dataset

    out = {"objects": object_set}
    for w in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            dataset.generate(d, scenes, seed=123, workers=w, progress=False, object_set=object_set)
            out[f"workers_{w}"] = scenes / (time.perf_counter() - t)
    out["scenes"] = scenes
    return out


def format_bench(what: str, res: dict) -> str:
    if what == "datagen":
        return (
            f"datagen ({res['objects']} objects): {res['workers_1']:.2f} scenes/s with 1 worker, "
            f"{res['workers_2']:.2f} scenes/s with 2 workers ({res['scenes']} scenes each)"
        )
    return "\n".join(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}" for k, v in res.items())


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def _median_ms(work) -> float:
    times = []
    for _ in range(REFERENCE_REPEATS):
        t = time.perf_counter()
        work()
        times.append(1000 * (time.perf_counter() - t))
    return float(np.median(times))


def machine() -> dict:
    """Which machine a benchmark ran on: its CPU, its cores and the time of a fixed reference work
    (torch's float32 products on 2 threads, a pure-Python loop; ms, medians). The toolkit's figures
    scale roughly with these: a machine with half the reference times runs a plan about twice as fast."""
    import torch

    a = torch.rand(REFERENCE_SIZE, REFERENCE_SIZE, generator=torch.Generator().manual_seed(0))

    def products():
        for _ in range(REFERENCE_PRODUCTS):
            a @ a

    def loop():
        s = 0
        for i in range(REFERENCE_LOOP):
            s += i

    before = torch.get_num_threads()
    torch.set_num_threads(2)  # the reference work's own threads, whatever the command's
    try:
        matmul = _median_ms(products)
    finally:
        torch.set_num_threads(before)
    return {
        "cpu": _cpu(),
        "cores": os.cpu_count(),
        "threads": 2,
        "matmul_ms": matmul,
        "python_loop_ms": _median_ms(loop),
    }
