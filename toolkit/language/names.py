"""Objects named by what the robot perceives: "red mug", "tall yellow box".

    seen = perceive(obs, rel, clf)    # one Perceived per visible segment

The category comes from the segment's cloud (models.classifier), the colour from the segment's
pixels in the rendered RGB image (their mean, named by hue, saturation and brightness).  When
two segments get the same name, a word tells them apart: "tall"/"short" when their heights
differ by HEIGHT_APART, else where they stand as the robot sees them ("left", "middle", "right").
The simulator's labels are never read here; they only grade (tests, the classifier's scores).
"""

import colorsys
from dataclasses import dataclass

import numpy as np

from .. import config as C
from ..models.classifier import classify
from ..world.sensing import Sensor

HEIGHT_APART = 0.03  # our choice: two same-named objects are "tall" and "short" when 3 cm apart in height
GREY_SATURATION = 0.22  # our choice: below this saturation a colour is white, grey or black
DARK_VALUE = 0.18  # our choice: below this brightness, black
BROWN_VALUE = 0.5  # our choice: an orange or red hue this dark is brown
HUES = (  # our choice: colour words by hue (degrees, upper bounds)
    (15, "red"),
    (40, "orange"),
    (70, "yellow"),
    (165, "green"),
    (200, "teal"),
    (255, "blue"),
    (290, "purple"),
    (340, "pink"),
    (360, "red"),
)
COLOURS = tuple(dict.fromkeys([w for _, w in HUES] + ["brown", "white", "grey", "black"]))
TELL_APART = ("tall", "short", "left", "middle", "right")


@dataclass
class Perceived:
    segment: int
    category: str
    colour: str
    name: str  # unique in the scene, e.g. "red mug" or "tall yellow box"
    confidence: float  # the classifier's probability of its category
    rgb: tuple  # the segment's mean colour in the image (0-1)
    height: float  # of its cloud (m)
    y: float  # its centroid's y (m): left is +y as the robot sees it
    centre: tuple = (0.0, 0.0, 0.0)  # its cloud's centroid (m, world frame): where it is (identity.py)


def colour_name(rgb) -> str:
    """A colour word for a mean RGB (0-1): by hue, or white / grey / black when unsaturated."""
    h, s, v = colorsys.rgb_to_hsv(*(float(c) for c in rgb))
    if v < DARK_VALUE:
        return "black"
    if s < GREY_SATURATION:
        return "white" if v > 0.7 else "grey"
    deg = 360 * h
    word = next(w for top, w in HUES if deg < top)
    if word in ("orange", "red") and v < BROWN_VALUE and deg >= 8:
        return "brown"
    return word


def segment_colours(obs) -> dict:
    """Mean RGB (0-1) of each object segment's pixels in obs.rgb."""
    if obs.rgb is None:
        raise ValueError("naming objects needs the RGB image: sense with observe(rgb=True)")
    out = {}
    for k in np.unique(obs.seg):
        if k > 0:
            out[int(k)] = tuple(float(c) for c in obs.rgb[obs.seg == k].reshape(-1, 3).mean(0) / 255.0)
    return out


def _tell_apart(group):
    """Words that tell same-named objects apart: by height if all differ enough, else by place."""
    hs = sorted(p.height for p in group)
    if len(group) == 2 and hs[1] - hs[0] >= HEIGHT_APART:
        return {p.segment: ("tall" if p.height == hs[1] else "short") for p in group}
    by_y = sorted(group, key=lambda p: -p.y)  # left (+y) first
    words = ["left", "right"] if len(group) == 2 else ["left"] + ["middle"] * (len(group) - 2) + ["right"]
    return {p.segment: w for p, w in zip(by_y, words)}


def name_segments(points, labels, colours: dict, rel, clf) -> list:
    """One Perceived per segment with at least MIN_VISIBLE_POINTS points and a colour."""
    ids = [k for k in sorted(colours) if (labels == k).sum() >= C.MIN_VISIBLE_POINTS]
    clouds = [points[labels == k] for k in ids]
    cats, probs = classify(rel, clf, clouds)
    seen = []
    for k, x, cat, p in zip(ids, clouds, cats, probs):
        colour = colour_name(colours[k])
        height = float(x[:, 2].max() - x[:, 2].min())
        centre = tuple(float(c) for c in x.mean(0))
        seen.append(Perceived(k, cat, colour, f"{colour} {cat}", float(p.max()), colours[k], height, centre[1], centre))
    for name in {p.name for p in seen}:
        group = [p for p in seen if p.name == name]
        if len(group) > 1:
            words = _tell_apart(group)
            for p in group:
                p.name = f"{words[p.segment]} {p.name}"
    return seen


def with_own_name(seen: list, segment: int, name: str) -> list:
    """`seen` with the object of `segment` called `name` (a user's object, by its file's name: "the
    padlock"), its category that name too; the others keep theirs."""
    import dataclasses

    return [dataclasses.replace(p, name=name, category=name) if p.segment == segment else p for p in seen]


def perceive(obs, rel, clf) -> list:
    """Name every visible object of an observation (it must hold the RGB image)."""
    return name_segments(obs.points, obs.labels, segment_colours(obs), rel, clf)


def world_colours(world) -> dict:
    """Each segment's mean colour in an RGB render of the world from the robot's camera."""
    with Sensor(world) as s:
        return segment_colours(s.observe(rgb=True))
