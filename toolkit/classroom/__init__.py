"""The classroom (ours): one page for a class, served on 127.0.0.1.

session   Session: the scene, the planner and the robot behind the page's buttons
server    the web server: its routes, each a call on the session
bench     `bench classroom`: a typed command's time to its first iteration and its placement
"""

from ..exports import exports

__all__, __getattr__ = exports(__name__, {"session": ("Session",), "server": ("serve",)})
