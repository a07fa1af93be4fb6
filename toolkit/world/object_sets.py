"""The novel objects a task's kitchen is made of: our held-out shapes or the YCB scans.

    names = task_objects("ycb")      # the names a task draws from
    spec = novel_object(name)        # its ObjectSpec, from whichever set holds the name

Training scenes never use either set (world.dataset draws the training families); the models meet
these objects only in tasks, evaluations, lessons and the classroom.
"""

from .. import config as C
from . import objects, ycb


def task_objects(object_set: str = C.OBJECT_SET) -> tuple:
    """The names of the set's objects that tasks draw from."""
    C.check_object_set(object_set)
    return objects.HELD_OUT if object_set == "procedural" else tuple(ycb.YCB)


def novel_object(name: str) -> objects.ObjectSpec:
    """A held-out shape by its name, or a YCB scan by its YCB name (e.g. "025_mug")."""
    return ycb.ycb_object(name) if name in ycb.YCB else objects.make_held_out(name)


def can_be_query(spec: objects.ObjectSpec) -> bool:
    """Whether a task may ask the robot to move this object: every held-out shape, and the YCB
    scans its hand can take (ycb.fits_hand: not the wide cans and boxes)."""
    return spec.name not in ycb.YCB or ycb.fits_hand(spec.name)
