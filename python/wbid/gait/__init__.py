"""Pure-numpy gait planning for legged robots: a static walk (crawl), a biped walk.

* :mod:`.trajectories` -- quintic / swing-foot trajectories and force ramps.
* :mod:`.support` -- support-polygon geometry and safe CoM targets.
* :mod:`.crawl` -- :class:`CrawlPlanner` producing CoM / swing / load references;
  :mod:`.commanded` -- :class:`CommandedCrawl`, a crawl planned a cycle at a time from a
  velocity command (:mod:`.commanded_trot`: a trot that follows one).
* :mod:`.biped` -- :class:`BipedPlanner`: footsteps, a ZMP reference, the CoM by preview
  control (:mod:`.preview_control`), the same references for a biped; a recovery step after a
  push (:mod:`.biped_push_recovery`).
* :mod:`.schedule` -- periodic gaits as data (:class:`Gait`, :data:`GAITS`: trot, pace, bound)
  and their contact schedule (:class:`GaitSchedule`); :mod:`.footholds` -- Raibert's footholds
  with the capture-point correction (:func:`raibert_foothold`).

This package depends only on numpy (no compiled ``wbid._wbid``, no mujoco).
"""

from .biped import BipedParams, BipedPhase, BipedPlanner
from .commanded import CommandedCrawl
from .crawl import PHASE_KINDS, CrawlParams, CrawlPlanner, GaitReference, Phase
from .footholds import raibert_foothold
from .schedule import GAITS, Gait, GaitSchedule, leg_names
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
    "GAITS",
    "Gait",
    "GaitSchedule",
    "leg_names",
    "raibert_foothold",
    "BipedParams",
    "BipedPhase",
    "BipedPlanner",
    "CommandedCrawl",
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
