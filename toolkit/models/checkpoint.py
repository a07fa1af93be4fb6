"""Checkpoints: a state dict plus metadata, loaded with torch.load(weights_only=True).

The shipped models live in the repository's checkpoints/ folder; `load_models` finds them from
any working folder, or in $TOOLKIT_CHECKPOINTS when that is set.
"""

import os
import pickle
import zipfile

import torch

from .. import __version__

FORMAT = 2  # the checkpoint layout this toolkit reads (pointnet offsets in units of each layer's radius)
SHIPPED = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "checkpoints")


def save(path: str, model: torch.nn.Module, meta: dict) -> None:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    torch.save(
        {
            "format": FORMAT,
            "version": __version__,
            "meta": meta,
            "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        },
        tmp,
    )
    os.replace(tmp, path)


def read(path: str) -> dict:
    """The checkpoint dict, with clear errors for missing, corrupt or incompatible files."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"checkpoint {path!r} not found; train it with `python -m toolkit train`")
    if os.path.isdir(path):
        raise ValueError(f"checkpoint {path!r} is a folder: give the .pt file")
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, pickle.UnpicklingError, zipfile.BadZipFile, EOFError, OSError) as e:
        raise ValueError(f"checkpoint {path!r} is corrupt or not a checkpoint ({type(e).__name__})") from None
    except Exception as e:  # torch.load raises many kinds on a file it cannot read
        raise ValueError(f"checkpoint {path!r} is not a checkpoint ({type(e).__name__})") from None
    if not isinstance(ck, dict) or "state_dict" not in ck:
        raise ValueError(f"checkpoint {path!r} is not a toolkit checkpoint")
    if ck.get("format") != FORMAT:
        raise ValueError(
            f"checkpoint {path!r} has format {ck.get('format')}, this toolkit reads format {FORMAT}; retrain it"
        )
    if not isinstance(ck["state_dict"], dict) or not isinstance(ck.get("meta"), dict):
        raise ValueError(f"checkpoint {path!r} is not a toolkit checkpoint (it needs its weights and its meta)")
    bad = [k for k, v in ck["state_dict"].items() if not isinstance(v, torch.Tensor) or not torch.isfinite(v).all()]
    if bad:
        raise ValueError(f"checkpoint {path!r} holds weights that are not numbers ({bad[0]}: NaN, inf or not a tensor)")
    return ck


def load(path: str, model: torch.nn.Module) -> tuple:
    """Load weights into `model` (its class must match the file); returns (model.eval(), meta)."""
    ck = read(path)
    try:
        model.load_state_dict(ck["state_dict"])
    except (RuntimeError, TypeError, AttributeError) as e:
        raise ValueError(f"checkpoint {path!r} does not fit {type(model).__name__}: {str(e).splitlines()[0]}") from None
    return model.eval(), ck["meta"]


def folder(path=None) -> str:
    """The checkpoint folder: `path` if given, else $TOOLKIT_CHECKPOINTS, else the shipped checkpoints/."""
    return path or os.environ.get("TOOLKIT_CHECKPOINTS") or SHIPPED


def model_paths(path: str | None = None, discriminator: str | None = None) -> tuple:
    """The relation/prior file and the discriminator file that load_models reads; discriminator:
    another discriminator file instead (a path, or a name in the folder)."""
    path = folder(path)
    disc = os.path.join(path, "discriminator.pt")
    if discriminator:
        disc = discriminator if os.path.exists(discriminator) else os.path.join(path, discriminator)
    return os.path.join(path, "relation.pt"), disc


def load_models(path: str | None = None, discriminator: str | None = None) -> tuple:
    """The relation/prior model and the discriminator, ready to plan with (see model_paths), e.g.
    load_models(discriminator="discriminator_edge.pt") for the one trained with edge negatives."""
    from .networks import Discriminator, RelationPrior

    rel_path, disc_path = model_paths(path, discriminator)
    rel, _ = load(rel_path, RelationPrior())
    disc, _ = load(disc_path, Discriminator())
    return rel, disc
