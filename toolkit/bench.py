"""Benchmarks that print their figures: datagen, pointnet, plan."""
import tempfile
import time


def bench_datagen(a):
    """Scenes per second for 1 and 2 workers (fresh folders, same seed)."""
    from . import dataset
    from . import config
    n = a.scenes or (4 if config.QUICK else 40)
    out = {}
    for w in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            dataset.generate(d, n, seed=123, workers=w, progress=False)
            out[f"workers_{w}"] = n / (time.perf_counter() - t)
    out["scenes"] = n
    return out


def run(what, a):
    if what == "datagen":
        return bench_datagen(a)
    if what == "pointnet":
        from .models_bench import bench_pointnet
        return bench_pointnet(a)
    if what == "plan":
        from .planner_bench import bench_plan
        return bench_plan(a)
    raise ValueError(what)


def format(what, res):
    if what == "datagen":
        return (f"datagen: {res['workers_1']:.2f} scenes/s with 1 worker, "
                f"{res['workers_2']:.2f} scenes/s with 2 workers ({res['scenes']} scenes each)")
    return "\n".join(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}" for k, v in res.items())
