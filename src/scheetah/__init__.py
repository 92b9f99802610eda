"""scheetah: the S-Cheetah quadruped with a 3-DOF active spine, in MuJoCo, with its RL recipe."""

__version__ = "0.1.0"

import os as _os

# Offscreen rendering without a display; MuJoCo reads this when first imported.
_os.environ.setdefault("MUJOCO_GL", "egl")
