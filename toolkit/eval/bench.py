"""Benchmarks that print their figures: datagen, pointnet, plan."""

import tempfile
import time

from .. import config as C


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
