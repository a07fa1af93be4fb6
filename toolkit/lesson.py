"""The lesson runner: every lesson takes --out, --headless, --step, --port, --seed, records its steps
in a viewer and writes its page, thumbnail and summary when it ends (stopped early too).

    with Lesson("01_kitchen_world", __doc__) as L:
        L.viewer.step("...")        # one animation frame per step
        L.say("...")                # narration, printed and kept in the page
        L.figure("settle time", x)  # the figure that matters, printed at the end
L.sizes holds the sizes of the run (toolkit.sizes): TOOLKIT_QUICK=1 chooses the quick ones, for tests.
"""

import argparse
import os
import shutil
import signal
import sys
import time

import numpy as np

from . import config
from .exercises import for_lesson
from .options import port, seed, writable_dir
from .sizes import chosen
from .viewer import page
from .viewer.colours import save_png
from .viewer.meshcat_viewer import Viewer


def _terminate(signum, frame):
    """SIGTERM stops a lesson as Ctrl-C does: the page is written and the viewer's server stopped."""
    raise KeyboardInterrupt


class Lesson:
    def __init__(self, name, doc="", argv=None, extra=None, try_this=None):
        """name: the page's name; doc: the lesson's docstring; extra(ap): the lesson's own options;
        try_this: (options, what to look for): one change for the student to run, shown at the end."""
        ap = argparse.ArgumentParser(description=doc)
        ap.add_argument("--out", default=os.path.join("out", name), help="folder for the page and images")
        ap.add_argument("--headless", action="store_true", help="no meshcat server, no waiting")
        ap.add_argument("--step", action="store_true", help="live: wait for Enter between steps")
        ap.add_argument("--port", type=port, default=7000, help="the live viewer's port (the next free one from here)")
        ap.add_argument("--seed", type=seed, default=0, help="the lesson's seed (0 to 2^31 - 1)")
        ap.add_argument(
            "--objects",
            choices=config.OBJECT_SETS,
            default=config.SHOWN_OBJECT_SET,
            help="the kitchen's objects: ycb (real scans) or procedural (our shapes); default "
            + config.SHOWN_OBJECT_SET,
        )
        if extra:
            extra(ap)
        self.args = ap.parse_args(argv)
        self.name, self.sizes, self.doc, self.try_this = name, chosen(), doc, try_this
        self.figures = {}
        try:
            writable_dir(self.args.out)
        except ValueError as e:
            ap.error(str(e))
        self.viewer = None
        self.thumb = None  # the start page's picture, if the lesson chooses one (thumbnail)
        self.t0 = time.time()

    def say(self, text: str) -> None:
        """Narration: printed, and kept in the page with the current step."""
        print(text, flush=True)
        if self.viewer is not None:
            self.viewer.note(text)

    def table(self, caption: str, header: list, rows: list) -> None:
        """A table shown in the page with the current step (and printed)."""
        print(caption)
        for r in [header, *rows]:
            print("  " + "  ".join(f"{c:.2f}" if isinstance(c, float) else str(c) for c in r))
        self.viewer.table(caption, header, rows)

    def image(self, caption: str, png_path: str) -> None:
        """A picture (PNG file) shown in the page with the current step."""
        self.viewer.image(caption, png_path)

    def path(self, filename: str) -> str:
        return os.path.join(self.args.out, filename)

    def figure(self, name: str, value) -> None:
        """A key figure: printed at the end and listed in the page (the first is the start page's)."""
        self.figures[name] = value

    def __enter__(self):
        """Start the viewer (and its server when live); SIGTERM from here on stops the lesson as Ctrl-C does."""
        signal.signal(signal.SIGTERM, _terminate)
        os.makedirs(self.args.out, exist_ok=True)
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
            script = getattr(sys.modules.get("__main__"), "__file__", None)
            source = open(script).read() if script and script.endswith(".py") else None
            rec, path = self.viewer.recording(), self.path(f"{self.name}.html")
            saved = page.save(
                rec,
                path,
                doc=self.doc,
                source=source,
                figures=self.figures,
                try_this=self._try(script),
                exercises=for_lesson(self.name),
            )
            self._thumbnail()
            self._summary()
            self._steps()
            print(f"page: {saved} ({os.path.getsize(saved) / 1e6:.1f} MB, {self.viewer.n_frames} frames)")
            sizes = "" if self.sizes.name == "full" else f" ({self.sizes.name} sizes)"
            print(f"took {time.time() - self.t0:.1f} s{sizes}")
            for k, v in self.figures.items():
                print(f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}")
        finally:
            self.viewer.close()
        if exc_type is KeyboardInterrupt:  # Ctrl-C or SIGTERM: the page above holds the steps so far
            print("stopped early: the page holds the steps so far", flush=True)
            raise SystemExit(130) from None
        return False

    def thumbnail(self, picture) -> None:
        """The start page's picture of this lesson (an RGB uint8 image, or a PNG file's path), instead
        of the robot camera's view of its first world."""
        self.thumb = picture if isinstance(picture, str) else np.asarray(picture, dtype=np.uint8)

    def _thumbnail(self):
        """<out>/thumbnail.png: the picture the lesson chose, else the robot camera's view of its first world."""
        if isinstance(self.thumb, str):
            shutil.copyfile(self.thumb, self.path("thumbnail.png"))
            return
        if self.thumb is not None:
            save_png(self.path("thumbnail.png"), self.thumb)
            return
        world = getattr(self.viewer, "first_world", None)
        if world is None:
            return
        from .world.sensing import Sensor

        with Sensor(world) as s:
            save_png(self.path("thumbnail.png"), s.observe(rgb=True).rgb)

    def _try(self, script):
        if not self.try_this:
            return None
        options, look_for = self.try_this
        return f"python lessons/{os.path.basename(script or self.name + '.py')} {options}", look_for

    def _steps(self):
        """<out>/steps.json: each step's title, its narration and the layers it draws (the tests check
        that a step's words are about what it draws)."""
        import json

        drawn = {}
        for name, k in self.viewer.layers.items():
            if k is not None:
                drawn.setdefault(k, []).append(name)
        steps = [
            {"title": st.title, "notes": [n[1] for n in st.notes if n[0] == "text"], "layers": sorted(drawn.get(k, []))}
            for k, st in enumerate(self.viewer.steps)
        ]
        with open(self.path("steps.json"), "w") as fh:
            json.dump(
                {
                    "goal": self.viewer.goal,
                    "intro": [n[1] for n in self.viewer.intro if n[0] == "text"],
                    "steps": steps,
                },
                fh,
            )

    def _summary(self):
        """<out>/summary.json: the lesson's title, first paragraph, figures and time, for the start page."""
        import json

        title, _, rest = self.doc.strip().partition("\n")
        paragraphs = [p.strip() for p in rest.strip("\n").split("\n\n") if p.strip() and not p.startswith("    ")]
        first = paragraphs[0].replace("\n", " ") if paragraphs else ""
        figures = {k: (v if isinstance(v, (int, float, str, bool)) else str(v)) for k, v in self.figures.items()}
        with open(self.path("summary.json"), "w") as fh:
            json.dump(
                {
                    "name": self.name,
                    "title": title,
                    "summary": first,
                    "figures": figures,
                    "seconds": round(time.time() - self.t0, 1),
                    "page": f"{self.name}.html",
                    "try_this": self.try_this[0] if self.try_this else None,
                    "thumbnail": os.path.exists(self.path("thumbnail.png")),
                },
                fh,
            )
