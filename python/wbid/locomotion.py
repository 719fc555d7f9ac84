"""The controller's side of the locomotion loop: a state estimate and contact flags → planner
reference → (push recovery | convex MPC) → :class:`~wbid.walk_controller.WalkController` torques.

One :class:`Locomotion` serves the simulated walk (:func:`wbid.walk.run_walk`, the plant a MuJoCo
model) and the ROS 2 controller node (:mod:`wbid.ros.controller_node`, the plant behind DDS): it
never reads a simulator, only what it is given each tick.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Optional

import numpy as np

from .walk_loop import com_offset_profile
from .walk_planning import is_biped, is_dynamic

if TYPE_CHECKING:  # pragma: no cover
    from .robots import RobotConfig
    from .walk_controller import WalkController

__all__ = ["Locomotion"]


class Locomotion:
    """Planner and controller of one robot, ticked by :meth:`reference` then :meth:`control`.

    Args:
        config: the robot's :class:`~wbid.robots.RobotConfig`.
        controller: its :class:`~wbid.walk_controller.WalkController`, started
            (:meth:`~wbid.walk_controller.WalkController.start`).
        planner: a :class:`~wbid.gait.CrawlPlanner`, :class:`~wbid.gait.BipedPlanner`,
            :class:`~wbid.gait.TrotPlanner` (then a :class:`~wbid.trot_mpc.TrotMpc` plans its
            forces), :class:`~wbid.gait.CommandedCrawl` or
            :class:`~wbid.gait.commanded_trot.CommandedTrot`.
        push_recovery: detect pushes from the controller's CoM state and step (crawl and biped
            plans: :mod:`wbid.gait.push_recovery`; a commanded crawl has none).
        early_touchdown: a swinging foot that touches down in the second half of its swing ends
            it there (the plan re-timed).
        record: keep ``touchdowns`` and ``support`` (a walk's logs; False for a controller that
            runs for hours: only ``early_touchdowns`` is counted).

    Attributes: ``mpc``, ``recovery`` (None when unused), ``touchdowns`` ([(t, foot, offset from
    the plan)]), ``early_touchdowns`` (their number before the plan's time), ``support`` /
    ``support_t`` (the support polygon of every new phase and its time).
    """

    def __init__(self, config: "RobotConfig", controller: "WalkController", planner: Any, push_recovery: bool = True,
                 early_touchdown: bool = True, record: bool = True):
        self.wc = controller
        self.record = bool(record)
        self.early_touchdowns = 0
        self.planner = planner
        self.early_touchdown = bool(early_touchdown)
        self.mpc = None
        self.recovery = None
        if is_dynamic(planner):
            from .trot_mpc import TrotMpc, single_body_inertia

            self.mpc = TrotMpc(planner, controller.mass, single_body_inertia(controller), controller.mu,
                               planner.mpc_params)
        elif push_recovery and hasattr(planner, "recover"):
            from .gait.biped_push_recovery import BipedPushRecovery
            from .gait.push_recovery import PushRecovery

            self.recovery = BipedPushRecovery(planner) if is_biped(config) else PushRecovery(planner)
        # the CoM height target may be offset from the standing one (config.base_height_offset):
        # reached smoothly during the initial dwell
        self.com_offset: Callable = com_offset_profile(float(config.base_height_offset),
                                                       planner.params.initial_dwell_duration)
        self.touchdowns: list = []
        self.support: list = []
        self.support_t: list = []
        self._last_phase = None

    def believed_foot(self, foot: str) -> np.ndarray:
        """Where the controller believes ``foot`` is (its model at the last state it was given)."""
        return np.array(self.wc.ctrl.state.frame_position(self.wc.foot_ids[foot]))

    def reference(self, t: float, touching: dict, foot_at: Optional[Callable] = None, due: bool = True):
        """The planner's reference at plan time ``t`` after this tick's events: early touchdowns
        of the feet ``touching`` ({foot: bool}) reports (at ``foot_at(foot)``, default
        :meth:`believed_foot`), a push reaction (only when the controller runs this tick,
        ``due``), the MPC's forces. Returns (reference, CoM offset (pos, vel, acc) or None)."""
        from .trot_mpc import base_state

        planner = self.planner
        if self.mpc is not None:  # the state the footholds and the MPC start from
            self.mpc.observe(t, *base_state(self.wc), contacts=touching)
        ref = planner.reference(t)
        landed = False
        for foot in planner.touchdown_candidates(t) if self.early_touchdown else ():
            if not touching[foot]:
                continue
            at = (foot_at or self.believed_foot)(foot)
            offset = planner.touchdown_offset(foot, t)  # (before the touchdown moves the plan)
            if planner.touchdown(foot, t, at):
                self.early_touchdowns += offset < 0
                if self.record:
                    self.touchdowns.append((t, foot, offset))
                landed = True
        if landed:
            ref = planner.reference(t)
        if self.recovery is not None and due:  # capture point from the controller's state
            from .gait.push_recovery import controller_state

            ref = self.recovery.update(t, ref, *controller_state(self.wc)) or ref
        if self.mpc is not None:
            ref = self.mpc.plan(t, ref)
        if ref.phase is not self._last_phase and self.record:
            self._last_phase = ref.phase
            self.support.append(np.array(ref.support_polygon))
            self.support_t.append(t)
        return ref, self.com_offset(t)

    def control(self, q: np.ndarray, v: np.ndarray, ref, offset=None):
        """The controller's (torques, solution) at the state (q, v) for ``ref``."""
        return self.wc.control(q, v, ref, offset)

    def summary(self) -> dict:
        """The push recovery's and the MPC's figures (keys of the walk's summary)."""
        out: dict = {}
        if self.recovery is not None:
            out.update(self.recovery.summary())
        if self.mpc is not None:
            out["early_touchdowns"] = self.early_touchdowns
            out["late_touchdowns"] = int(self.planner.late_touchdowns)
            out.update(self.mpc.summary())
        return out
