import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("TOOLKIT_QUICK", "1")
