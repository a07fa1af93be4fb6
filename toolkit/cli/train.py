"""`train relation|head|discriminator|thresholds|classifier|all`: the models, trained on the project's own data."""

import dataclasses
import os
import sys

from ..options import positive_int, scenes, seed, writable_dir
from . import COMMANDS


def add_commands(sub):
    p = sub.add_parser("train", help=COMMANDS["train"][1])
    p.add_argument(
        "model",
        choices=["relation", "head", "discriminator", "thresholds", "classifier", "all"],
        help="relation: e, e_Z, p_rho and pi jointly; head: p_rho again, long, on the frozen e of"
        " <out>/relation.pt (or --init); discriminator: f; thresholds: p_rho's decision thresholds;"
        " classifier: object categories on e(x) (ours); all: these five, and f with edge negatives"
        " fine-tuned from f",
    )
    _add_data_options(p)
    _add_run_options(p)
    _add_model_options(p)
    p.set_defaults(fn=main)


def _add_data_options(p):
    """Where the scenes come from and the checkpoints go."""
    p.add_argument("--data", default="data/train", help="training scenes (a `generate` folder)")
    p.add_argument(
        "--head-data",
        default=None,
        metavar="DIR",
        help="head: its training scenes (default --data); the shipped head reads data/train5k, twice the joint run's",
    )
    p.add_argument("--test", default="data/test", help="held-out scenes for the metrics in the checkpoint")
    p.add_argument("--val", default="data/val", help="validation scenes for the thresholds (seed 3)")
    p.add_argument("--out", default="checkpoints", help="where the checkpoints go")
    p.add_argument(
        "--generate",
        type=scenes,
        default=None,
        metavar="N",
        help="first generate N fresh training scenes (and N/12, from 50 to 200, test and validation ones)",
    )


def _add_run_options(p):
    """How long, from where and how the run goes."""
    p.add_argument("--steps", type=positive_int, default=None, help="optimisation steps (default: the shipped runs')")
    p.add_argument("--seed", type=seed, default=0, help="training seed")
    p.add_argument("--threads", type=positive_int, default=2, help="torch threads (set once, as the command starts)")
    p.add_argument(
        "--no-resume",
        "--fresh",
        dest="no_resume",
        action="store_true",
        help="start afresh instead of going on from a stopped run",
    )
    p.add_argument(
        "--init",
        default=None,
        metavar="CKPT",
        help="start from this checkpoint's weights (same model) instead of random ones: a fine-tune",
    )


def _add_model_options(p):
    """The discriminator's variants (ours)."""
    p.add_argument(
        "--edge-negatives",
        action="store_true",
        help="discriminator: move a share (EDGE_NEG_SHARE) of the negatives past their support's edge"
        " (ours; checkpoints/discriminator_edge.pt); without it, the paper's negatives only",
    )
    p.add_argument(
        "--hide",
        action="store_true",
        help="discriminator: leave out of each example's region the scene points its object would hide"
        " from the camera, as the planner does (ours, world/occlusion.py)",
    )


def main(a):
    from ..models.classifier import train_classifier
    from ..models.head import train_head
    from ..models.train import TrainSettings, train
    from ..world import dataset

    writable_dir(a.out)
    workers = os.cpu_count() or 1
    for folder in (a.data, a.head_data):
        if folder and os.path.exists(os.path.join(folder, "meta.json")):
            if dataset.read_meta(folder).get("objects", "procedural") != "procedural":
                raise ValueError(f"{folder!r} holds YCB scenes: the models train on the procedural families only")
    if a.generate:
        held = min(200, max(50, a.generate // 12))
        for folder, n, data_seed in ((a.data, a.generate, 1), (a.test, held, 2), (a.val, held, 3)):
            dataset.generate(folder, n, seed=data_seed, workers=workers)
    settings = TrainSettings(
        steps=a.steps or a.sizes.train_steps,
        seed=a.seed,
        resume=not a.no_resume,
        edge_negatives=a.edge_negatives,
        hide=a.hide,
        init=a.init,
        auc_examples=a.sizes.auc_examples,
    )
    names = ["relation", "head", "discriminator", "edge", "thresholds", "classifier"]
    for name in names if a.model == "all" else [a.model]:
        if name == "head":  # p_rho again on the frozen encoder of <out>/relation.pt
            init = a.init if a.model == "head" else None
            train_head(a.head_data or a.data, a.out, init, a.test, a.seed, settings.steps)
            continue
        if name == "classifier":  # on the encoder of <out>/relation.pt
            rel_path = os.path.join(a.out, "relation.pt")
            train_classifier(a.data, a.out, rel_path, a.test, a.seed, a.sizes.classifier_tasks)
            continue
        if name == "edge":  # f with edge negatives too, fine-tuned from the f just trained
            edge = dataclasses.replace(settings, edge_negatives=True, init=os.path.join(a.out, "discriminator.pt"))
            train("discriminator", a.data, a.out, a.test, edge)
            continue
        if name != "thresholds":
            train(name, a.data, a.out, a.test, settings)
            continue
        _thresholds(a, workers)


def _thresholds(a, workers):
    """p_rho's thresholds on --val (generated first where it holds no scenes) for <out>/relation.pt."""
    from ..models.train import train_thresholds
    from ..world import dataset, seeds

    rel = os.path.join(a.out, "relation.pt")
    if not os.path.exists(rel):
        raise FileNotFoundError(f"{rel!r} is missing: the thresholds tune it; train it first (`train relation`)")
    if not os.path.isdir(a.val) or not any(n.startswith("shard_") for n in os.listdir(a.val)):
        print(f"generating validation scenes in {a.val} (seed {seeds.DATA_VAL})", file=sys.stderr)
        dataset.generate(a.val, a.sizes.held_out_scenes, seed=seeds.DATA_VAL, workers=workers)
    train_thresholds(a.val, a.out)
