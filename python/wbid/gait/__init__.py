"""Pure-numpy static-walk (crawl) gait planning for legged robots.

* :mod:`.trajectories` -- quintic / swing-foot trajectories and force ramps.
* :mod:`.support` -- support-polygon geometry and safe CoM targets.
* :mod:`.crawl` -- :class:`CrawlPlanner` producing CoM / swing / load references.

This package depends only on numpy (no compiled ``wbid._wbid``, no mujoco).
"""

from .crawl import PHASE_KINDS, CrawlParams, CrawlPlanner, GaitReference, Phase
from .support import (
    chebyshev_center,
    edge_distances,
    inside_with_margin,
    safe_com_target,
    support_polygon,
)
from .trajectories import quintic, quintic_profile, smooth_ramp, swing_trajectory

__all__ = [
    "PHASE_KINDS",
    "CrawlParams",
    "CrawlPlanner",
    "GaitReference",
    "Phase",
    "chebyshev_center",
    "edge_distances",
    "inside_with_margin",
    "safe_com_target",
    "support_polygon",
    "quintic",
    "quintic_profile",
    "smooth_ramp",
    "swing_trajectory",
]
