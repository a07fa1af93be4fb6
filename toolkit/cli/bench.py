"""`bench datagen|pointnet|plan`: speed figures, printed (never asserted by the tests)."""

import json

from .. import config as C
from ..eval.bench import bench_datagen, format_bench
from ..eval.bench_plan import bench_plan
from ..eval.bench_pointnet import bench_pointnet
from ..options import positive_int
from .evaluate import NO_HIDE_HELP


def add_commands(sub):
    b = sub.add_parser("bench", help="benchmarks: datagen, pointnet, plan")
    b.add_argument(
        "what",
        choices=["datagen", "pointnet", "plan"],
        help="datagen: scenes/s; pointnet: discriminator poses/s against a naive reference; plan: plan time",
    )
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument("--scenes", type=positive_int, default=None, help="datagen / plan: scenes (default 40 / 20)")
    b.add_argument("--checkpoints", default=None, help="plan: the models' folder (default: the shipped checkpoints/)")
    b.add_argument("--no-hide", action="store_true", help="plan: " + NO_HIDE_HELP)
    b.set_defaults(fn=main)


def main(a):
    if a.what == "datagen":
        res = bench_datagen(a.scenes or (4 if C.QUICK else 40))
    elif a.what == "pointnet":
        res = bench_pointnet(2 if C.QUICK else 7)
    else:
        res = bench_plan(a.scenes or (3 if C.QUICK else 20), not a.no_hide, a.checkpoints)
    print(json.dumps(res) if a.json else format_bench(a.what, res))
