"""Table 2: per-predicate F1 of the learned p_rho and of the rule baseline on held-out scenes
(3,000 ordered pairs), the %True/%False rows, the share of examples with every predicate right,
and the discriminator's ROC AUC (real placements against ones shifted 2-15 cm).
"""

import os
import sys

from .. import config as C
from ..models import batches as X
from ..models.checkpoint import folder, load_models
from ..models.metrics import discriminator_auc, relation_scores
from ..models.thresholds import load as load_thresholds
from ..world import dataset, seeds

PAPER_T2 = {
    "learned": dict(zip(C.PREDICATES[:9], (0.92, 0.93, 0.74, 0.65, 0.90, 0.92, 0.88, 0.90, 0.70))),
    "baseline": dict(zip(C.PREDICATES[:9], (0.95, 0.95, 0.67, 0.87, 0.91, 0.94, 0.90, 0.31, 0.01))),
    "all_correct": {"learned": 0.694, "baseline": 0.585},
}


def ensure_test_data(
    path: str, scenes: int = 200, workers: int | None = None, object_set: str = C.OBJECT_SET, cluster: str | None = None
) -> str:
    """The held-out test scenes (seeds.DATA_TEST) of the object set, generated first where the
    folder holds none (by `workers` local processes, default all cores, or on the Dask cluster at
    `cluster`); a folder of the other set is refused."""
    if not os.path.isdir(path) or not any(n.startswith("shard_") for n in os.listdir(path)):
        print(f"generating held-out test scenes in {path} (seed {seeds.DATA_TEST})", file=sys.stderr)
        workers = 1 if cluster else workers or os.cpu_count() or 1
        dataset.generate(path, scenes, seeds.DATA_TEST, workers, object_set=object_set, cluster=cluster)
    held = dataset.read_meta(path).get("objects", "procedural")
    if held != object_set:
        raise ValueError(f"{path!r} holds {held} scenes, not {object_set}: give --data another folder")
    return path


def table2(
    data: str,
    checkpoints: str | None = None,
    discriminator: str | None = None,
    examples: int = 3000,
    seed: int = 0,
    auc_examples: int = C.AUC_EXAMPLES,
    draws: int = C.RELATION_DRAWS,
) -> dict:
    """Table 2 on the held-out scenes in `data`: F1 of p_rho (at 0.5 and at the tuned thresholds;
    each pair's mean over `draws` subsamples of its clouds) and of the rule baseline on `examples`
    ordered pairs, and the discriminator's AUC with and without hiding on `auc_examples` placements."""
    if examples < 1:
        raise ValueError(f"--examples must be at least 1, not {examples}")
    if draws < 1:
        raise ValueError(f"--draws must be at least 1, not {draws}")
    rel, disc = load_models(checkpoints, discriminator)
    scenes = X.load_scenes(data)  # loaded once for both parts
    if not scenes:
        raise ValueError(f"{data!r} holds no scenes")
    out = relation_scores(rel, scenes, examples, seed, load_thresholds(folder(checkpoints)), draws)
    out["discriminator"] = discriminator_auc(disc, scenes, auc_examples, seed)
    # ... and with each region hiding what its object would hide from the camera, as the planner shows f
    out["discriminator_hidden"] = discriminator_auc(disc, scenes, auc_examples, seed, hide=True)
    out["paper"], out["data"] = PAPER_T2, data
    return out


def format_table2(out: dict) -> str:
    lines = []
    lines.append(
        f"Table 2 on {out['examples']} held-out ordered pairs ({out['data']}), p_rho's mean over {out['draws']}"
        " subsamples of each pair's clouds; paper in brackets"
    )
    lines.append(f"{'':10s}" + "".join(f"{p[:9]:>10s}" for p in C.PREDICATES))
    for who in [w for w in ("learned", "learned_tuned", "baseline") if w in out["f1"]]:
        row = []
        for p in C.PREDICATES:
            v, ref = out["f1"][who][p], PAPER_T2["learned" if who == "learned_tuned" else who].get(p)
            row.append(f"{'-' if v is None else f'{v:.2f}':>5s}" + (f"[{ref:.2f}]" if ref is not None else "     "))
        lines.append(f"{who[:10]:10s}" + "".join(f"{r:>10s}" for r in row))
    for row in ("true", "false"):
        lines.append(f"%{row:9s}" + "".join(f"{100 * out[row][p]:>9.1f}%" for p in C.PREDICATES))
    ac = out["all_correct"]
    lines.append(
        f"all predicates correct: learned {100 * ac['learned']:.1f}% [69.4], "
        f"baseline {100 * ac['baseline']:.1f}% [58.5] (learned incl. aligned {100 * ac['learned_with_aligned']:.1f}%)"
    )
    for who in ("learned", "baseline"):
        conf = out["confusion"][who]
        lines.append(
            f"{who} errors: "
            + ", ".join(
                f"{p} {c['false_positives']} false + {c['misses']} missed"
                for p, c in conf.items()
                if out["f1"][who][p] is not None
            )
        )
    if "touching_by_seen_gap" in out:
        lines.append(
            "learned touching by the seen clouds' closest distance, true / false pairs: false + missed: "
            + ", ".join(
                f"{band} {c['true']} / {c['false']}: {c['false_positives']} + {c['misses']}"
                for band, c in out["touching_by_seen_gap"].items()
            )
        )
    if "thresholds" in out:
        lines.append(
            "learned_tuned: p_rho at the thresholds tuned on validation scenes ("
            + ", ".join(f"{p} {t:.2f}" for p, t in out["thresholds"].items())
            + f"); all correct {100 * ac['learned_tuned']:.1f}%"
        )
    return "\n".join(lines + _discriminator_lines(out))


def _discriminator_lines(out: dict) -> list:
    """Table 2's lines on f: its ROC AUC against shifted placements and against the edge ones."""
    lines = []
    d = out["discriminator"]
    lines.append(f"discriminator ROC AUC {d['auc']:.3f} on {d['examples']} real vs 2-15 cm shifted placements")
    lines.append(
        f"  and (ours) {d['auc_edge']:.3f} against {d['edge_examples']} placements moved just past their support's edge"
        f" ({100 * d['edge_rejected']:.0f}% of them at f <= {C.EPS_F})"
    )
    d = out["discriminator_hidden"]
    lines.append(
        f"  with the points each placement would hide left out, as the planner shows f (ours): AUC {d['auc']:.3f},"
        f" {d['auc_edge']:.3f} against the edge placements ({100 * d['edge_rejected']:.0f}% rejected)"
    )
    return lines
