"""The lesson framework: every lesson (and the demo) takes --out, --headless, --step, --port, --seed.

    with Lesson("01_kitchen_world", __doc__) as L:
        L.viewer.step("...")        # one animation frame per step
        L.say("...")                # narration, printed and kept in the page
        L.figure("settle time", x)  # the figure that matters, printed at the end
TOOLKIT_QUICK=1 shrinks sizes (config.QUICK) so the whole set runs fast in tests.
"""
import argparse
import os
import time

from .. import config
from .meshcat_viewer import Viewer


class Lesson:
    def __init__(self, name, doc="", argv=None, extra=None):
        ap = argparse.ArgumentParser(description=doc)
        ap.add_argument("--out", default=os.path.join("out", name), help="folder for the page and images")
        ap.add_argument("--headless", action="store_true", help="no meshcat server, no waiting")
        ap.add_argument("--step", action="store_true", help="live: wait for Enter between steps")
        ap.add_argument("--port", type=int, default=7000)
        ap.add_argument("--seed", type=int, default=0)
        if extra:
            extra(ap)
        self.args = ap.parse_args(argv)
        self.name, self.quick = name, config.QUICK
        self.figures = {}
        os.makedirs(self.args.out, exist_ok=True)
        self.viewer = Viewer(live=not self.args.headless, port=self.args.port, step=self.args.step, title=name)
        self.viewer.look_at()
        self.t0 = time.time()

    def say(self, text):
        print(text, flush=True)

    def path(self, filename):
        return os.path.join(self.args.out, filename)

    def figure(self, name, value):
        self.figures[name] = value

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            page = self.viewer.save_html(self.path(f"{self.name}.html"))
            print(f"page: {page} ({os.path.getsize(page) / 1e6:.1f} MB, {self.viewer.n_frames} frames)")
            print(f"took {time.time() - self.t0:.1f} s" + (" (quick mode)" if self.quick else ""))
            for k, v in self.figures.items():
                print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
        finally:
            self.viewer.close()
        return False


def save_png(path, image):
    """RGB uint8 or a float map (saved with a colour map) as PNG."""
    import cv2
    import numpy as np
    if image.dtype != np.uint8:
        x = np.asarray(image, float)
        valid = x > 0
        lo, hi = (x[valid].min(), x[valid].max()) if valid.any() else (0, 1)
        x = np.where(valid, (x - lo) / max(hi - lo, 1e-9), 0)
        image = cv2.applyColorMap((255 * x).astype(np.uint8), cv2.COLORMAP_VIRIDIS)[..., ::-1]
        image[~valid] = 0
    cv2.imwrite(path, np.ascontiguousarray(image[..., ::-1]) if image.ndim == 3 else image)
    return path
