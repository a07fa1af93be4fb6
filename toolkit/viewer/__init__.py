"""The viewer (it only observes): meshcat scenes drawn from what the chapters return, live on
127.0.0.1 or recorded into one self-contained HTML page.

    meshcat_viewer   Viewer: layers, steps, animation; it records
    recording        Recording: what a page shows (steps, narration, legend, the scene's commands); framing
    page             the page: render(recording) and save(recording, path)
    drawing          the sensed cloud, the planner's iterations, the arm's motion
    colours          colour schemes, and pictures saved as PNG
    classroom_page   the classroom's page
    server           meshcat's bridge on 127.0.0.1, run as the viewer's own child process
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "drawing": ("show_execution", "show_plan", "show_sensed"),
        "colours": ("PALETTE", "crop", "save_png", "score_colors", "segment_colors", "spotlight"),
        "meshcat_viewer": ("Viewer",),
        "page": ("render", "save"),
        "recording": ("OVERVIEW", "Recording", "framing"),
    },
)
