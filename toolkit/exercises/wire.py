"""Values sent between the grader and the process that runs a student's code, as data only.

    save(path, value)      # a JSON tree beside an .npz of its arrays
    value = load(path)     # read back with allow_pickle=False: a student's process can send data, never code

What travels: None, bools, numbers (nan and inf too), text, lists, tuples, dicts with text keys,
numpy arrays and scalars, torch tensors, and the camera (sensing.Camera).  Anything else a
student's function returns arrives as Unsupported(its type's name), which no case accepts.
"""

import json
import os
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Unsupported:
    """A value of a type that does not travel (what the student's function returned instead)."""

    kind: str


def _out(v, arrays: dict):
    import torch

    from ..world.sensing import Camera

    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, np.integer)) and not isinstance(v, np.bool_):
        return {"int": int(v)}
    if isinstance(v, (float, np.floating)):
        return {"float": repr(float(v))}
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, (np.ndarray, torch.Tensor)):
        key = f"a{len(arrays)}"
        tensor = isinstance(v, torch.Tensor)
        arrays[key] = v.detach().cpu().numpy() if tensor else v
        return {"array": key, "torch": tensor}
    if isinstance(v, Camera):
        return {"camera": {k: _out(getattr(v, k), arrays) for k in ("K", "pos", "R", "width", "height")}}
    if isinstance(v, (list, tuple)):
        return {"tuple" if isinstance(v, tuple) else "list": [_out(x, arrays) for x in v]}
    if isinstance(v, dict) and all(isinstance(k, str) for k in v):
        return {"dict": {k: _out(x, arrays) for k, x in v.items()}}
    return {"unsupported": type(v).__name__}


def _in(t, arrays):
    import torch

    from ..world.sensing import Camera

    if t is None or isinstance(t, (bool, str)):
        return t
    (kind, v), *_ = t.items()
    if kind == "int":
        return int(v)
    if kind == "float":
        return float(v)
    if kind == "array":
        a = arrays[v]
        return torch.from_numpy(a.copy()) if t.get("torch") else a
    if kind == "camera":
        return Camera(**{k: _in(x, arrays) for k, x in v.items()})
    if kind in ("list", "tuple"):
        items = [_in(x, arrays) for x in v]
        return tuple(items) if kind == "tuple" else items
    if kind == "dict":
        return {k: _in(x, arrays) for k, x in v.items()}
    return Unsupported(str(v))


def save(path: str, value) -> None:
    """`value` as path + ".npz", then path + ".json" (renamed into place: once it is there, both are)."""
    arrays = {}
    tree = _out(value, arrays)
    np.savez(path + ".npz", **arrays)
    with open(path + ".json.part", "w") as fh:
        json.dump(tree, fh, allow_nan=False)
    os.replace(path + ".json.part", path + ".json")


def load(path: str):
    """What save() wrote at `path`; numbers, text and arrays only (no pickle is ever read)."""
    with open(path + ".json") as fh:
        tree = json.load(fh)
    with np.load(path + ".npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    return _in(tree, arrays)
