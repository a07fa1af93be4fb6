"""A recorded viewer session, as the page reads it: steps on meshcat's animation timeline, their
narration and framing, the legend, and the scene's commands.  The Viewer records; page.py reads.
"""

from dataclasses import dataclass, field

import numpy as np

FPS = 20  # animation frames per second of page time: one recorded motion frame is 1/20 s of simulation
STEP_SECONDS = 1.0  # our choice: a step without motion holds the page for 1 s when played
OVERVIEW = ((0.05, -1.0, 1.25), (0.5, 0.0, 0.0))  # our choice: the camera (eye, target) that shows the whole kitchen


def framing(points, distance: float | None = None) -> tuple:
    """A camera (eye, target) that frames points (N, 3) from the robot's side and above."""
    pts = np.asarray(points, float).reshape(-1, 3)
    lo, hi = pts.min(0), pts.max(0)
    target = (lo + hi) / 2
    d = distance or max(0.3, 1.2 * float(np.linalg.norm(hi - lo)))
    view = np.array([-0.25, -0.75, 0.8])  # from the robot's right, in front and above, as OVERVIEW
    return tuple(target + d * view / np.linalg.norm(view)), tuple(target)


@dataclass
class Step:
    title: str
    first: int  # first animation frame
    frames: int  # how many frames it holds
    camera: tuple | None = None  # (eye, target) it frames, or None to keep the view
    notes: list = field(default_factory=list)  # narration and pictures: ("text", str) or ("image", caption, b64 png)
    origin: int | None = None  # the line of the lesson script that made it (pages group steps by cell)


@dataclass
class Recording:
    title: str
    goal: str | None  # the task in words, e.g. "put the sauce bottle left of the cookie box"
    intro: list  # narration before the first step
    steps: list  # Step records, in order
    legend: dict  # label -> (css colour, style): what the colours mean
    commands: list  # every meshcat command of the scene (base64 msgpack), the animation included
