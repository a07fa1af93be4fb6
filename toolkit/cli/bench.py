"""`bench datagen|pointnet|plan`: speed figures, printed (never asserted by the tests)."""

import json

from .. import config as C
from ..options import tasks
from . import COMMANDS
from .shared import add_models, add_no_hide


def add_commands(sub):
    b = sub.add_parser("bench", help=COMMANDS["bench"][1])
    b.add_argument(
        "what",
        choices=["datagen", "pointnet", "plan", "classroom"],
        help="datagen: scenes/s; pointnet: discriminator poses/s against a naive reference; plan: plan time;"
        " classroom: a typed command's time to its first drawn iteration and to its final placement",
    )
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument(
        "--scenes", type=tasks, default=None, help="datagen / plan / classroom: scenes (default 40 / 20 / 10)"
    )
    add_models(b, which="plan: ")
    add_no_hide(b, "plan: ")
    b.set_defaults(fn=main)


def main(a):
    from ..eval.bench import bench_datagen, format_bench
    from ..eval.bench_plan import bench_plan
    from ..eval.bench_pointnet import bench_pointnet

    if a.what == "datagen":
        res = bench_datagen(a.scenes or (4 if C.QUICK else 40))
    elif a.what == "pointnet":
        res = bench_pointnet(2 if C.QUICK else 7)
    elif a.what == "classroom":
        from ..classroom.bench import bench

        res = bench(a.scenes or (2 if C.QUICK else 10), a.checkpoints)
        if not a.json:
            print(
                f"classroom, {res['scenes']} commands from a warm server: first iteration drawn after"
                f" {res['first_iteration_s_median']:.2f} s (median; max {res['first_iteration_s_max']:.2f} s),"
                f" final placement after {res['final_s_median']:.2f} s; seen by the page after"
                f" {res['seen_first_s_median']:.2f} s and {res['seen_final_s_median']:.2f} s"
            )
            return
    else:
        res = bench_plan(a.scenes or (3 if C.QUICK else 20), not a.no_hide, a.checkpoints)
    print(json.dumps(res) if a.json else format_bench(a.what, res))
