"""The check's page: the toolkit's placements and the student's, drawn from above on the scene the
camera saw, with the check's lines beside them (one self-contained HTML file)."""

import base64
import html
import io
import os

import numpy as np

COLOURS = {"toolkit": "tab:green", "yours": "tab:orange"}  # our choice: the reference green, the student's orange
SIZES = {"toolkit": 14, "yours": 2}  # the reference's points drawn larger, so that yours show on them where they agree
AROUND = 0.35  # our choice (m): each panel shows the scene this far around the anchor


def placements_page(path: str, title: str, lines: list, panels: list) -> str:
    """panels: (caption, scene points (N, 3), anchor points, {"toolkit": cloud or None, "yours": cloud or None})."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 4), squeeze=False)
    for ax, (caption, scene, anchor, placed) in zip(axes[0], panels):
        c = anchor.mean(0)
        near = (np.abs(scene[:, :2] - c[:2]) < AROUND).all(1)
        ax.scatter(scene[near, 1], scene[near, 0], s=1, c="0.8")
        ax.scatter(anchor[:, 1], anchor[:, 0], s=2, c="tab:blue", label="anchor")
        for who, cloud in placed.items():
            if cloud is not None:
                ax.scatter(cloud[:, 1], cloud[:, 0], s=SIZES[who], c=COLOURS[who], label=f"placed: {who}", alpha=0.5)
        ax.set_xlim(c[1] + AROUND, c[1] - AROUND), ax.set_ylim(c[0] - AROUND, c[0] + AROUND)
        ax.set_title(caption, fontsize=8)
        ax.set_xlabel("y (m, left is +)"), ax.set_ylabel("x (m, away from the robot)")
        ax.set_aspect("equal"), ax.legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    picture = base64.b64encode(buf.getvalue()).decode()
    text = "".join(f"<li>{html.escape(line)}</li>" for line in lines)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w") as fh:
        fh.write(
            f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title></head>"
            f"<body style='font-family:sans-serif;max-width:1200px'><h1>{html.escape(title)}</h1><ul>{text}</ul>"
            f"<img alt='placements from above' src='data:image/png;base64,{picture}'></body></html>"
        )
    return path


def panel(task, caption: str, placed: dict) -> tuple:
    """A panel of `task`'s scene as the camera saw it, the query left out."""
    obs = task.obs
    keep = obs.labels != task.query
    clouds = {k: None if v is None else np.asarray(v) for k, v in placed.items()}
    return caption, obs.points[keep], obs.points[obs.labels == task.anchor], clouds
