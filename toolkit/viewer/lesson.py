"""The lesson framework: every lesson (and the demo) takes --out, --headless, --step, --port, --seed.

    with Lesson("01_kitchen_world", __doc__) as L:
        L.viewer.step("...")        # one animation frame per step
        L.say("...")                # narration, printed and kept in the page
        L.figure("settle time", x)  # the figure that matters, printed at the end
TOOLKIT_QUICK=1 shrinks sizes (config.QUICK) so the whole set runs fast in tests.
"""

import argparse
import os
import signal
import sys
import time

from .. import config
from ..options import port, writable_dir
from .meshcat_viewer import Viewer


def _terminate(signum, frame):
    """SIGTERM stops a lesson as Ctrl-C does: the page is written and the viewer's server stopped."""
    raise KeyboardInterrupt


class Lesson:
    def __init__(self, name, doc="", argv=None, extra=None):
        ap = argparse.ArgumentParser(description=doc)
        ap.add_argument("--out", default=os.path.join("out", name), help="folder for the page and images")
        ap.add_argument("--headless", action="store_true", help="no meshcat server, no waiting")
        ap.add_argument("--step", action="store_true", help="live: wait for Enter between steps")
        ap.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")
        ap.add_argument("--seed", type=int, default=0, help="the lesson's seed")
        if extra:
            extra(ap)
        self.args = ap.parse_args(argv)
        self.name, self.quick = name, config.QUICK
        self.figures = {}
        try:
            writable_dir(self.args.out)
        except ValueError as e:
            ap.error(str(e))
        self.viewer = None
        self.t0 = time.time()

    def say(self, text):
        print(text, flush=True)

    def path(self, filename):
        return os.path.join(self.args.out, filename)

    def figure(self, name, value):
        self.figures[name] = value

    def __enter__(self):
        """Start the viewer (and its server when live); SIGTERM from here on stops the lesson as Ctrl-C does."""
        signal.signal(signal.SIGTERM, _terminate)
        try:
            a = self.args
            self.viewer = Viewer(live=not a.headless, port=a.port, step=a.step, title=self.name)
            self.viewer.look_at()
        except BaseException:
            self.__exit__(*sys.exc_info())
            raise
        return self

    def __exit__(self, exc_type, exc, tb):
        if self.viewer is None:
            return False
        try:
            page = self.viewer.save_html(self.path(f"{self.name}.html"))
            print(f"page: {page} ({os.path.getsize(page) / 1e6:.1f} MB, {self.viewer.n_frames} frames)")
            print(f"took {time.time() - self.t0:.1f} s" + (" (quick mode)" if self.quick else ""))
            for k, v in self.figures.items():
                print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
        finally:
            self.viewer.close()
        if exc_type is KeyboardInterrupt:  # Ctrl-C or SIGTERM: the page above holds the steps so far
            print("stopped early: the page holds the steps so far", flush=True)
            raise SystemExit(130) from None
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
