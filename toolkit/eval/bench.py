"""Benchmarks that print their figures: datagen, pointnet, plan."""

import tempfile
import time


def bench_datagen(scenes: int = 40) -> dict:
    """Scenes per second for 1 and 2 workers (fresh folders, same seed)."""
    from ..world import dataset

    out = {}
    for w in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            dataset.generate(d, scenes, seed=123, workers=w, progress=False)
            out[f"workers_{w}"] = scenes / (time.perf_counter() - t)
    out["scenes"] = scenes
    return out


def format_bench(what: str, res: dict) -> str:
    if what == "datagen":
        return (
            f"datagen: {res['workers_1']:.2f} scenes/s with 1 worker, "
            f"{res['workers_2']:.2f} scenes/s with 2 workers ({res['scenes']} scenes each)"
        )
    return "\n".join(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}" for k, v in res.items())
