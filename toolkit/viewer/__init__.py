"""The viewer (it only observes): meshcat scenes drawn from what the chapters return, live on
127.0.0.1 or recorded into one self-contained HTML page, and the lesson framework.

    meshcat_viewer   Viewer: layers, steps, animation, the exported page; colour schemes
    drawing          the sensed cloud, the planner's iterations, the arm's motion
    lesson           Lesson: the options and the page every lesson shares
    server           meshcat's bridge on 127.0.0.1, run as the viewer's own child process
"""

from .drawing import show_execution, show_plan, show_sensed
from .lesson import Lesson, save_png
from .meshcat_viewer import PALETTE, Viewer, score_colors, segment_colors

__all__ = [
    "PALETTE",
    "Lesson",
    "Viewer",
    "save_png",
    "score_colors",
    "segment_colors",
    "show_execution",
    "show_plan",
    "show_sensed",
]
