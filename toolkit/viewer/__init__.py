"""The viewer (it only observes): meshcat scenes drawn from what the chapters return, live on
127.0.0.1 or recorded into one self-contained HTML page, and the lesson framework.

    meshcat_viewer   Viewer: layers, steps, animation, the exported page; colour schemes
    drawing          the sensed cloud, the planner's iterations, the arm's motion
    lesson           Lesson: the options and the page every lesson shares
    server           meshcat's bridge on 127.0.0.1, run as the viewer's own child process
"""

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


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .drawing import show_execution, show_plan, show_sensed  # noqa: F401 (returned below)
    from .lesson import Lesson, save_png  # noqa: F401 (returned below)
    from .meshcat_viewer import PALETTE, Viewer, score_colors, segment_colors  # noqa: F401 (returned below)

    return locals()[name]
