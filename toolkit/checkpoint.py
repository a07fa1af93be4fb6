"""Checkpoints: a state dict plus metadata, loaded with torch.load(weights_only=True)."""
import os
import pickle
import zipfile

import torch

from . import __version__

FORMAT = 2   # bump when model shapes or input units change incompatibly (2: offsets in radii)


def save(path, model, meta):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    torch.save({"format": FORMAT, "version": __version__, "meta": meta,
                "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()}}, tmp)
    os.replace(tmp, path)


def read(path):
    """The checkpoint dict, with clear errors for missing, corrupt or incompatible files."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"checkpoint {path!r} not found; train it with `python -m toolkit train`")
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, pickle.UnpicklingError, zipfile.BadZipFile, EOFError, OSError) as e:
        raise ValueError(f"checkpoint {path!r} is corrupt or not a checkpoint ({type(e).__name__})") from None
    if not isinstance(ck, dict) or "state_dict" not in ck:
        raise ValueError(f"checkpoint {path!r} is not a toolkit checkpoint")
    if ck.get("format") != FORMAT:
        raise ValueError(f"checkpoint {path!r} has format {ck.get('format')}, this toolkit reads format {FORMAT}; retrain it")
    return ck


def load(path, model):
    """Load weights into `model` (its class must match the file); returns (model.eval(), meta)."""
    ck = read(path)
    try:
        model.load_state_dict(ck["state_dict"])
    except RuntimeError as e:
        raise ValueError(f"checkpoint {path!r} does not fit {type(model).__name__}: {str(e).splitlines()[0]}") from None
    return model.eval(), ck["meta"]
