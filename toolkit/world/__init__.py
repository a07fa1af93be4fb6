"""Chapter 1, the world: a MuJoCo kitchen with the Panda and random objects, what its camera
sees, and the predicates that hold between objects.

    kitchen      counter, cabinet, drawer, large box (dm_control.mjcf)
    objects      trimesh object families and the eight held-out objects
    panda        the Franka Panda from example-robot-data's URDF (MuJoCo and placo alike)
    scene        SceneSpec -> World, settled by physics; random scenes from a seed
    sensing      RGB-D rendering -> segmented world-frame point cloud; the pinhole camera
    occlusion    what a placed cloud would hide from the camera
    predicates   the ten predicates: ground truth (exact state) and the rule baseline (clouds)
    tasks        a scene with a query, an anchor and a goal, as the evaluations pose it
    dataset      shards of generated scenes for training
"""

__all__ = [
    "Camera",
    "Observation",
    "SceneSpec",
    "Sensor",
    "Task",
    "World",
    "build_world",
    "make_task",
    "random_world",
    "settle",
]


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .scene import SceneSpec, World, build_world, random_world, settle  # noqa: F401 (returned below)
    from .sensing import Camera, Observation, Sensor  # noqa: F401 (returned below)
    from .tasks import Task, make_task  # noqa: F401 (returned below)

    return locals()[name]
