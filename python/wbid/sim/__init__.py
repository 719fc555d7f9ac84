"""MuJoCo bridge for wbid (pure Python): simulator, conversions, ground models, video.

All public functions use Pinocchio conventions:
q = [p, quat (x, y, z, w), joints], v = [base linear vel LOCAL, angular LOCAL, joint rates].
"""

import os

# Offscreen rendering backend: must be chosen before mujoco is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

from .conversions import JointMap, quat_wxyz_to_xyzw, quat_xyzw_to_matrix, quat_xyzw_to_wxyz  # noqa: E402
from .ground import GroundParams, GroundPatch, soft_contact_params  # noqa: E402
from .mujoco_sim import MujocoSim  # noqa: E402

__all__ = [
    "GroundParams",
    "GroundPatch",
    "JointMap",
    "MujocoSim",
    "quat_wxyz_to_xyzw",
    "quat_xyzw_to_matrix",
    "quat_xyzw_to_wxyz",
    "soft_contact_params",
]
