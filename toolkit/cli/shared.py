"""The options several commands share, each declared once."""

from .. import config as C
from ..options import port, workers

CHECKPOINTS_HELP = "the models' folder (default: the shipped checkpoints/)"
DISCRIMINATOR_HELP = "another discriminator file (path or name in --checkpoints), e.g. discriminator_edge.pt"
NO_HIDE_HELP = (
    "score f on the scene as it was seen (Eq. 2's T as the paper writes it), not with the points the "
    "placed query would hide from the camera left out (world/occlusion.py)"
)


def add_models(p, discriminator: bool = False, which: str = "") -> None:
    """--checkpoints (and --discriminator); which: the sub-commands they apply to, as a help prefix."""
    p.add_argument("--checkpoints", default=None, help=which + CHECKPOINTS_HELP)
    if discriminator:
        p.add_argument("--discriminator", default=None, help=which + DISCRIMINATOR_HELP)


def add_object_set(p, default: str = C.OBJECT_SET, help: str | None = None, folder: bool = False) -> None:
    """--objects: the novel objects of the task's kitchen (folder: or a folder of the user's meshes)."""
    if not folder:
        p.add_argument(
            "--objects",
            choices=C.OBJECT_SETS,
            default=default,
            help=help or f"the task's objects: procedural (our shapes) or ycb (real scans); default {default}",
        )
        return
    p.add_argument(
        "--objects",
        default=default,
        metavar="SET|DIR",
        help=f"the tasks' objects: procedural (our shapes), ycb (real scans), or a folder of your meshes (.stl,"
        f" .obj, .ply) as the queries of table1 and table3, in a kitchen of YCB scans; default {default}",
    )
    add_mesh_units(p, "DIR's meshes'")


def own_objects(a) -> tuple:
    """(the kitchen's object set, the user's objects of --objects DIR, {file: why it is left out}):
    each mesh read and asked for a grasp; a set name gives no objects of the user's."""
    import os

    from ..robot.grasp import offers_grasp
    from ..world.user_object import load_folder

    if a.objects in C.OBJECT_SETS:
        return a.objects, (), {}
    if not os.path.isdir(a.objects):
        raise ValueError(f"--objects {a.objects!r}: give procedural, ycb or a folder of meshes")
    objects, left_out = load_folder(a.objects, a.scale, a.density)
    kept = []
    for spec in objects:
        why = offers_grasp(spec.mesh)
        if why:
            left_out[spec.name] = why
        else:
            kept.append(spec)
    if not kept:
        why = "; ".join(f"{k}: {v}" for k, v in left_out.items())
        raise ValueError(f"--objects {a.objects}: none of its meshes can be used ({why})")
    return C.SHOWN_OBJECT_SET, tuple(kept), left_out


def add_user_object(p) -> None:
    """--object and --scale: the user's own mesh as the task's query."""
    p.add_argument(
        "--object",
        default=None,
        metavar="PATH",
        help="your own mesh (.obj, .stl, .ply) in the place of the task's query, with its anchor and goal",
    )
    add_mesh_units(p, "--object's")


def add_mesh_units(p, whose: str) -> None:
    """--scale and --density of a user's mesh (or a folder of them)."""
    from ..config import USER_DENSITY

    p.add_argument("--scale", type=float, default=1.0, help=f"{whose} scale to metres (0.001 for millimetres)")
    p.add_argument(
        "--density",
        type=float,
        default=USER_DENSITY,
        help=f"{whose} density (kg/m^3), its mass from its volume (default {USER_DENSITY:g}: the YCB objects' median)",
    )


def user_object(a):
    """--object read and checked, before any other work (one line and exit 2 for a bad mesh or one
    the hand cannot take), or None."""
    from ..robot.grasp import offers_grasp
    from ..world.user_object import load_user_object

    if a.object is None:
        if getattr(a, "scale", 1.0) != 1.0:
            raise ValueError("--scale scales --object's mesh: give --object FILE with it")
        return None
    if getattr(a, "scene", None):
        raise ValueError("--object takes the place of a task's query: give --seed, not --scene")
    spec = load_user_object(a.object, a.scale, a.density)
    why = offers_grasp(spec.mesh)
    if why:
        raise ValueError(f"--object {a.object}: {why}")
    return spec


def add_no_hide(p, which: str = "") -> None:
    p.add_argument("--no-hide", action="store_true", help=which + NO_HIDE_HELP)


def add_live_viewer(p) -> None:
    """--step and --port: the live meshcat view on 127.0.0.1."""
    p.add_argument("--step", action="store_true", help="live viewer on 127.0.0.1: wait for Enter between steps")
    p.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")


def add_goal_or_command(p, goal_help: str, command_help: str) -> None:
    """--goal and --command: a goal in predicates, or a command in words (a goal is a one-step command)."""
    p.add_argument("--goal", default=None, help=goal_help)
    p.add_argument("--command", default=None, help=command_help)


def goal_of(text: str | None) -> tuple | None:
    """--goal's predicates, checked: None where no goal was given."""
    from ..world import predicates as P

    if text is None:
        return None
    goal = tuple(g.strip() for g in text.split(",") if g.strip())
    for g in goal:
        if g not in P.INDEX:
            raise ValueError(f"unknown predicate {g!r}; choose from {', '.join(P.PREDICATES)}")
    if not goal:
        raise ValueError(f"the goal is empty; give one or more of {', '.join(P.PREDICATES)}")
    return goal


def add_fanout(p) -> None:
    """--workers and --cluster: where the jobs (shards, tasks, trials) run (toolkit.fanout)."""
    p.add_argument("--workers", type=workers, default=1, help="local worker processes (default 1: this one)")
    p.add_argument(
        "--cluster",
        default=None,
        metavar="ADDRESS",
        help="run the jobs on a Dask cluster: its scheduler's address, e.g. tcp://10.0.0.5:8786"
        " (default: $DASK_SCHEDULER_ADDRESS where it is set)",
    )


def fanout_of(a):
    """--workers and --cluster, the cluster checked now (one clear line where it cannot be reached)."""
    from ..fanout import from_options

    return from_options(a.workers, a.cluster)
