"""Semantic placement toolkit: Paxton et al., CoRL 2021, in MuJoCo."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede `import mujoco`
__version__ = "0.1.0"
