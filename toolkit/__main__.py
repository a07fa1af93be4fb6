"""python -m toolkit <command>: one command line for the whole toolkit."""
import argparse
import json
import sys


def _generate(a):
    from . import dataset
    dataset.generate(a.out, a.scenes, a.seed, a.workers, noise=not a.no_noise,
                     families=a.families.split(",") if a.families else None)
    print(f"wrote {a.scenes} scenes to {a.out}")


def _inspect(a):
    from . import dataset
    info = dataset.inspect(a.dir)
    if a.json:
        print(json.dumps(info))
    else:
        print(f"{info['scenes']} scenes, {info['pairs']} ordered pairs")
        for p, v in info["prevalence"].items():
            print(f"  {p:12s} {100 * v:5.1f}% true")


def _bench(a):
    from . import bench
    res = bench.run(a.what, a)
    print(json.dumps(res) if a.json else bench.format(a.what, res))


def _lazy(module, fn):
    def run(a):
        import importlib
        return getattr(importlib.import_module(f"toolkit.{module}"), fn)(a)
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m toolkit", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="generate a dataset of random kitchen scenes")
    g.add_argument("--scenes", type=int, required=True)
    g.add_argument("--out", required=True)
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--workers", type=int, default=1)
    g.add_argument("--families", default=None, help="comma-separated training families (default: all)")
    g.add_argument("--no-noise", action="store_true", help="turn the sensor noise model off")
    g.set_defaults(fn=_generate)

    i = sub.add_parser("inspect", help="summarise a dataset folder")
    i.add_argument("dir")
    i.add_argument("--json", action="store_true")
    i.set_defaults(fn=_inspect)

    from .occlusion import NO_HIDE_HELP
    b = sub.add_parser("bench", help="benchmarks: datagen, pointnet, plan")
    b.add_argument("what", choices=["datagen", "pointnet", "plan"])
    b.add_argument("--json", action="store_true")
    b.add_argument("--scenes", type=int, default=None)
    b.add_argument("--no-hide", action="store_true", help=NO_HIDE_HELP)
    b.set_defaults(fn=_bench)

    d = sub.add_parser("demo", help="the main job: a kitchen scene, sensed, planned and shown")
    d.add_argument("--out", default="out/demo")
    d.add_argument("--headless", action="store_true")
    d.add_argument("--step", action="store_true")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--port", type=int, default=7000)
    d.add_argument("--json", action="store_true")
    d.add_argument("--goal", default=None, help="comma-separated goal predicates (default: a random direction)")
    d.add_argument("--checkpoints", default="checkpoints")
    d.set_defaults(fn=_lazy("demo", "main"))

    for name, module, fn, helptext in _extra_commands():
        p = sub.add_parser(name, help=helptext)
        module_obj = __import__(f"toolkit.{module}", fromlist=["add_arguments"])
        module_obj.add_arguments(p)
        p.set_defaults(fn=_lazy(module, fn))

    a = ap.parse_args(argv)
    from . import config
    hide = config.HIDE_OCCLUDED
    config.HIDE_OCCLUDED = hide and not getattr(a, "no_hide", False)    # --no-hide, for this command only
    try:
        a.fn(a)
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        config.HIDE_OCCLUDED = hide
    return 0


def _extra_commands():
    """Commands whose arguments live next to their code (name, module, function, help)."""
    import importlib.util
    out = []
    for name, module, fn, h in [("train", "train", "main", "train a model: relation, prior, discriminator, all"),
                                ("eval", "evaluate", "main", "evaluations: table1, table2, table3, fig4"),
                                ("plan", "plan_cli", "main", "plan a placement on a scene")]:
        if importlib.util.find_spec(f"toolkit.{module}") is not None:
            out.append((name, module, fn, h))
    return out


if __name__ == "__main__":
    sys.exit(main())
