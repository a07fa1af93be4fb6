"""`bench datagen|pointnet|plan|classroom|cluster`: speed figures, printed (never asserted by the tests)."""

import json

from .. import config as C
from ..options import positive_int, tasks
from . import COMMANDS
from .shared import add_models, add_no_hide


def add_commands(sub):
    b = sub.add_parser("bench", help=COMMANDS["bench"][1])
    b.add_argument(
        "what",
        choices=["datagen", "pointnet", "plan", "classroom", "cluster"],
        help="datagen: scenes/s; pointnet: discriminator poses/s against a naive reference; plan: plan time;"
        " classroom: a typed command's time to its first drawn iteration and to its final placement, and"
        " Execute's; cluster: scenes/s and Table 1 tasks/s on local workers and on a local Dask cluster",
    )
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument(
        "--scenes",
        type=tasks,
        default=None,
        help="datagen / plan / classroom / cluster: scenes (default 40 / 20 / 10 / 16)",
    )
    b.add_argument(
        "--students", type=positive_int, default=1, help="classroom: also this many students at once (e.g. 8)"
    )
    b.add_argument(
        "--objects",
        choices=C.OBJECT_SETS,
        default=None,
        help=f"datagen / plan: the scenes' objects (default: generate's {C.OBJECT_SET} for datagen, plan's"
        f" {C.SHOWN_OBJECT_SET} for plan)",
    )
    b.add_argument(
        "--cluster",
        default=None,
        metavar="ADDRESS",
        help="classroom: the room's work on this Dask scheduler's workers (or $DASK_SCHEDULER_ADDRESS)",
    )
    add_models(b, which="plan: ")
    add_no_hide(b, "plan: ")
    b.set_defaults(fn=main)


def main(a):
    from ..eval.bench import format_bench, machine

    res = _run(a)
    res["machine"] = machine()  # after the figures, on the same machine: which machine they come from
    if a.json:
        print(json.dumps(res))
        return
    if a.what == "cluster":
        from ..eval.bench_cluster import format_bench_cluster

        print(format_bench_cluster(res))
    elif a.what == "classroom":
        print(_classroom_text(res))
    else:
        print(format_bench(a.what, {k: v for k, v in res.items() if k != "machine"}))
    print(_machine_text(res["machine"]))


def _run(a) -> dict:
    from ..eval.bench import bench_datagen
    from ..eval.bench_plan import bench_plan
    from ..eval.bench_pointnet import bench_pointnet

    if a.what == "datagen":
        return bench_datagen(a.scenes or a.sizes.bench_datagen_scenes, a.objects or C.OBJECT_SET)
    if a.what == "cluster":
        from ..eval.bench_cluster import bench_cluster

        sizes = a.sizes
        scenes = a.scenes or sizes.bench_cluster_scenes
        return bench_cluster(scenes, sizes.bench_cluster_tasks, sizes.bench_cluster_workers)
    if a.what == "pointnet":
        return bench_pointnet(a.sizes.bench_pointnet_rounds)
    if a.what == "classroom":
        from ..classroom.bench import bench
        from ..classroom.limits import MAX_STUDENTS

        if a.students > MAX_STUDENTS:
            raise ValueError(f"--students {a.students}: a classroom keeps at most {MAX_STUDENTS} sessions")

        from ..dask_address import cluster_address

        cluster = cluster_address(a.cluster)
        students = min(a.students, a.sizes.bench_classroom_students or a.students)
        scenes = a.scenes or a.sizes.bench_classroom_scenes
        return bench(scenes, a.checkpoints, students, cluster, a.sizes.bench_classroom_think)
    scenes = a.scenes or a.sizes.bench_plan_scenes
    goals = a.sizes.bench_plan_goals
    return bench_plan(scenes, not a.no_hide, a.checkpoints, a.objects or C.SHOWN_OBJECT_SET, goals)


def _machine_text(m) -> str:
    return (
        f"machine: {m['cpu']}, {m['cores']} cores; reference work {m['matmul_ms']:.1f} ms (float32 products,"
        f" {m['threads']} torch threads), {m['python_loop_ms']:.1f} ms (a Python loop): figures from two machines"
        " compare in the ratio of these"
    )


def _classroom_text(res) -> str:
    def s(v):
        return "-" if v is None else f"{v:.2f} s"

    where = f"on the Dask cluster at {res['cluster']}" if res["cluster"] else "in the server"
    text = (
        f"classroom ({where}, {res['slots']} slots), {res['scenes']} commands, one student alone: first iteration"
        f" drawn after {s(res['first_iteration_s_median'])} (median; p90 {s(res['first_iteration_s_p90'])}), final"
        f" placement after {s(res['final_s_median'])}; Execute {s(res['execute_s_median'])} to its outcome, its end"
        f" state drawn after {s(res['end_state_s_median'])}, the arm drawn at {res['execute_fps'] or 0:.1f} frames/s;"
        f" every goal held in {res['every_goal_holds']} of {res['planned']} planned"
    )
    if "students" in res:
        text += (
            f"\n{res['students']} students at once: first iteration after"
            f" {s(res['students_first_iteration_s_median'])} (median), {s(res['students_first_iteration_s_p90'])}"
            f" (p90); Execute {s(res['students_execute_s_median'])} (median), {s(res['students_execute_s_p90'])}"
            f" (p90); waited {s(res['students_waited_s_median'])} (median); longest line {res['queue_longest']};"
            f" planned {res['students_planned']}, every goal held in {res['students_every_goal_holds']}"
        )
    return text
