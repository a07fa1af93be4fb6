"""`generate` and `inspect`: datasets of random kitchen scenes; `decompose`: the YCB objects' parts."""

import json
import os
import sys

from .. import config as C
from ..options import scenes, seed, writable_dir, writable_file
from . import COMMANDS
from .shared import add_fanout, add_object_set, fanout_of

PAPER_PREVALENCE = dict(zip(C.PREDICATES[:9], (0.139, 0.140, 0.046, 0.050, 0.043, 0.043, 0.290, 0.127, 0.056)))


def add_commands(sub):
    g = sub.add_parser("generate", help=COMMANDS["generate"][1])
    g.add_argument("--scenes", type=scenes, required=True, help="how many scenes")
    g.add_argument("--out", required=True, help="the dataset folder (a stopped run resumes there)")
    g.add_argument("--seed", type=seed, default=0, help="dataset seed (scene s is built from seed (seed, s))")
    add_fanout(g)
    g.add_argument("--families", default=None, help="comma-separated training families (default: all)")
    add_object_set(
        g,
        help="the scenes' objects: procedural (the training families, default) or ycb (real scans,"
        " for test scenes: the models never train on them)",
    )
    g.add_argument("--no-noise", action="store_true", help="turn the sensor noise model off")
    g.add_argument(
        "--fresh", action="store_true", help="remove the dataset already in --out and start it again (no resume)"
    )
    g.add_argument(
        "--layout",
        choices=C.LAYOUTS,
        default=C.LAYOUT,
        help="dense: the paper's clutter, objects beside, touching and on each other (default);"
        " sparse: objects dropped apart",
    )
    g.set_defaults(fn=generate)
    i = sub.add_parser("inspect", help=COMMANDS["inspect"][1])
    i.add_argument("dir", help="a dataset folder")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(fn=inspect)
    d = sub.add_parser("decompose", help=COMMANDS["decompose"][1])
    d.add_argument("--objects", default=None, help="comma-separated YCB names (default: the whole set)")
    d.add_argument("--out", default=None, help="the parts file (default: the one the toolkit ships)")
    d.set_defaults(fn=decompose)


def generate(a):
    from ..world import dataset

    writable_dir(a.out)
    fan = fanout_of(a)
    if a.fresh:
        dataset.start_afresh(a.out)
    dataset.generate(
        a.out,
        a.scenes,
        a.seed,
        fan.workers,
        noise=not a.no_noise,
        families=a.families.split(",") if a.families else None,
        shard_scenes=a.sizes.shard_scenes,
        layout=a.layout,
        object_set=a.objects,
        cluster=fan.cluster,
    )
    print(f"wrote {a.scenes} scenes to {a.out}")


def inspect(a):
    from ..world import dataset

    info = dataset.inspect(a.dir)
    info["paper_prevalence"] = PAPER_PREVALENCE
    if a.json:
        print(json.dumps(info))
        return
    if not info["complete"]:
        print(
            f"incomplete: {info['scenes']} of the {info['scenes_asked']} scenes asked for; run the same"
            " `generate` command again to finish it",
            file=sys.stderr,
        )
    print(f"{info['scenes']} scenes, {info['pairs']} ordered pairs (paper's held-out data in brackets)")
    for p, v in info["prevalence"].items():
        ref = f" [{100 * PAPER_PREVALENCE[p]:4.1f}%]" if p in PAPER_PREVALENCE else ""
        print(f"  {p:12s} {100 * v:5.1f}% true{ref}")


def decompose(a):
    """Every YCB object's convex parts into the parts file; unchanged scans keep theirs."""
    from tqdm import tqdm

    from ..world import ycb

    names = a.objects.split(",") if a.objects else list(ycb.YCB)
    for n in names:
        ycb.stl_path(n)  # an unknown name is refused before any work
    path = a.out or ycb.PARTS_FILE
    if a.out:
        writable_file(a.out)
    with tqdm(total=len(names), desc="objects", file=sys.stderr) as bar:
        ycb.make_parts(names, path, progress=lambda name: bar.update())
    print(f"parts: {path} ({len(names)} objects, {os.path.getsize(path) / 1e3:.0f} KB)")
