"""Colour schemes (segments, scores) and pictures saved as PNG."""

import numpy as np

PALETTE = np.array(
    [
        [0.62, 0.62, 0.62],
        [0.90, 0.10, 0.10],
        [0.10, 0.45, 0.95],
        [0.10, 0.75, 0.20],
        [0.95, 0.60, 0.05],
        [0.60, 0.20, 0.85],
        [0.05, 0.80, 0.80],
        [0.95, 0.30, 0.65],
        [0.55, 0.35, 0.10],
        [0.70, 0.80, 0.10],
    ]
)


def segment_colors(labels) -> np.ndarray:
    """RGB in [0, 1] per point: grey for the static scene (0), a palette colour per object id."""
    labels = np.asarray(labels)
    return PALETTE[np.where(labels <= 0, 0, (labels - 1) % (len(PALETTE) - 1) + 1)]


def score_colors(scores) -> np.ndarray:
    """Red (low) -> yellow -> green (high) for scores in [0, 1]."""
    s = np.clip(np.asarray(scores, float), 0, 1)[:, None]
    return np.concatenate([np.clip(2 - 2 * s, 0, 1), np.clip(2 * s, 0, 1), 0.1 * np.ones_like(s)], 1)


def css(rgb) -> str:
    """An (r, g, b) in [0, 1] as a CSS colour."""
    return "#" + "".join(f"{int(round(255 * float(c))):02x}" for c in list(rgb)[:3])


def save_png(path: str, image) -> str:
    """RGB uint8 or a float map (saved with a colour map) as PNG."""
    import cv2

    if image.dtype != np.uint8:
        x = np.asarray(image, float)
        valid = x > 0
        lo, hi = (x[valid].min(), x[valid].max()) if valid.any() else (0, 1)
        x = np.where(valid, (x - lo) / max(hi - lo, 1e-9), 0)
        image = cv2.applyColorMap((255 * x).astype(np.uint8), cv2.COLORMAP_VIRIDIS)[..., ::-1]
        image[~valid] = 0
    cv2.imwrite(path, np.ascontiguousarray(image[..., ::-1]) if image.ndim == 3 else image)
    return path


def spotlight(rgb, seg, colours: dict, dim: float = 0.45) -> np.ndarray:
    """The image with the segments in `colours` ({segment: (r, g, b) 0-1}) tinted and the rest dimmed."""
    out = np.asarray(rgb, dtype=np.float32) * dim
    for k, c in colours.items():
        on = seg == k
        out[on] = 0.4 * np.asarray(rgb, dtype=np.float32)[on] + 0.6 * 255 * np.asarray(c, dtype=np.float32)
    return out.clip(0, 255).astype(np.uint8)


def crop(rgb, mask, margin: int = 12, size: int = 240) -> np.ndarray:
    """The image cut to the mask's box (plus a margin), enlarged by whole pixels to about `size` high."""
    ys, xs = np.nonzero(mask)
    if not len(ys):
        return np.asarray(rgb)
    h, w = mask.shape
    y0, y1 = max(0, ys.min() - margin), min(h, ys.max() + margin + 1)
    x0, x1 = max(0, xs.min() - margin), min(w, xs.max() + margin + 1)
    part = np.asarray(rgb)[y0:y1, x0:x1]
    k = max(1, size // max(1, part.shape[0]))
    return part.repeat(k, 0).repeat(k, 1)
