"""A crawl driven by a velocity command (a joystick, a ROS ``Twist``): planned a cycle at a time.

:class:`CommandedCrawl` answers the same calls as :class:`~wbid.gait.CrawlPlanner` (``reference``,
the touchdown calls) for a walk of unknown length. It starts standing; whenever its current plan
has ended (all feet down, the CoM re-centred) and the command is not zero, it plans one more gait
cycle from where the last one ended — its footholds, CoM reference and heading — with the step
length and turning rate of the command at that moment. A zero command holds the last stance, so
a command change takes effect at the next cycle boundary (a crawl cannot change its step once a
foot is in the air).

The command's speed is the average over a planned cycle, its final re-centring included; it is
clipped to ``max_speed`` (default: the config's step length per cycle, the gait as tuned) and the
yaw rate to ``max_yaw_rate``. A crawl steps along its heading: a lateral speed is not followed.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np

from .crawl import CrawlParams, CrawlPlanner

__all__ = ["CommandedCrawl"]


class CommandedCrawl:
    """A crawl that plans a cycle at a time from the latest :meth:`command`.

    Args:
        foot_names: stepping order, as :class:`CrawlPlanner`'s.
        initial_feet: initial footholds {foot: (3,)}, world frame.
        initial_com: initial CoM (3,); its height is kept.
        params: the gait (step height, durations, margin; its ``step_length`` is the largest step,
            unless ``max_speed`` is given; ``n_cycles`` / ``distance`` / ``forward_speed`` are
            ignored). ``params.initial_dwell_duration``: standing still before the first cycle
            can start.
        initial_heading: initial heading (yaw, rad).
        max_speed: largest |forward speed| followed (m/s).
        max_yaw_rate: largest |yaw rate| followed (rad/s).
        deadband: speeds (m/s) and yaw rates (rad/s) below it count as zero.

    Attributes: ``current`` (the cycle being walked, or the last one, as a :class:`CrawlPlanner`;
    the first is the standing plan), ``n_cycles`` (cycles planned so far), ``clipped`` (commands
    clipped so far), ``lateral_ignored`` (commands with a lateral speed), ``last_error`` (why the last cycle could not be planned: the
    robot then keeps standing, or None).
    """

    def __init__(self, foot_names: Sequence[str], initial_feet: dict, initial_com: Sequence[float],
                 params: Optional[CrawlParams] = None, initial_heading: float = 0.0,
                 max_speed: Optional[float] = None, max_yaw_rate: float = 0.2, deadband: float = 1e-3):
        base = params if params is not None else CrawlParams()
        self.foot_names = tuple(foot_names)
        nf = len(self.foot_names)
        self.base_params = dataclasses.replace(base, n_cycles=0, distance=None, forward_speed=None,
                                               final_dwell_duration=0.0)
        # one planned cycle: its steps and the final re-centring shift
        self.segment_duration = self.base_params.cycle_duration(nf) + self.base_params.com_shift_duration
        self.max_speed = float(max_speed) if max_speed is not None else abs(base.step_length) / self.segment_duration
        self.max_yaw_rate = float(max_yaw_rate)
        self.deadband = float(deadband)
        if not (self.max_speed >= 0 and self.max_yaw_rate >= 0 and self.deadband >= 0):
            raise ValueError("max_speed, max_yaw_rate and deadband must be >= 0")
        self.current = CrawlPlanner(self.foot_names, initial_feet, initial_com, self.base_params, initial_heading)
        self.params = self.current.params
        self._start = self.current.pose(0)[0]
        self._distance = 0.0
        self.n_cycles = 0
        self.clipped = 0
        self.lateral_ignored = 0
        self.last_error: Optional[str] = None
        self._failed: Optional[tuple] = None  # the command whose cycle could not be planned
        self._speed = 0.0
        self._yaw_rate = 0.0

    # ------------------------------------------------------------------ the command
    def command(self, speed: float, lateral_speed: float = 0.0, yaw_rate: float = 0.0) -> tuple[float, float]:
        """Set the forward speed (m/s, body frame) and yaw rate (rad/s) for the next cycles;
        returns them as followed (clipped; non-finite values raise ValueError). A crawl steps
        along its heading: a lateral speed is not followed (counted in ``lateral_ignored``)."""
        if not (math.isfinite(speed) and math.isfinite(lateral_speed) and math.isfinite(yaw_rate)):
            raise ValueError(f"a command must be finite, got {speed!r}, {lateral_speed!r}, {yaw_rate!r}")
        self.lateral_ignored += abs(lateral_speed) > self.deadband
        s = min(max(float(speed), -self.max_speed), self.max_speed)
        w = min(max(float(yaw_rate), -self.max_yaw_rate), self.max_yaw_rate)
        if (s, w) != (speed, yaw_rate):
            self.clipped += 1
        self._speed, self._yaw_rate = s, w
        return s, w

    @property
    def moving_command(self) -> bool:
        return abs(self._speed) > self.deadband or abs(self._yaw_rate) > self.deadband

    # ------------------------------------------------------------------ the plan
    @property
    def duration(self) -> float:
        """A commanded walk has no planned end."""
        return math.inf

    @property
    def planned_distance(self) -> float:
        """The step lengths planned so far (m)."""
        return self._distance

    def planned_chord(self) -> np.ndarray:
        """The planned base displacement from the start to the current plan's end (2, world)."""
        return self.current.pose(self.current.n_cycles)[0] - self._start

    def reference(self, t: float):
        """The reference at ``t`` (a new cycle is planned here when the last has ended and the
        command moves)."""
        if t >= self.current.duration and self.moving_command and (self._speed, self._yaw_rate) != self._failed:
            self._plan_cycle(float(t))
        return self.current.reference(t)

    def _plan_cycle(self, t: float) -> None:
        last = self.current
        end = last.reference(last.duration)
        nf = len(self.foot_names)
        cycle = self.base_params.cycle_duration(nf)
        # the command's averages over the cycle and its re-centring
        params = dataclasses.replace(self.base_params, n_cycles=1, initial_dwell_duration=0.0,
                                     step_length=self._speed * self.segment_duration,
                                     yaw_rate=self._yaw_rate * self.segment_duration / cycle)
        try:
            nxt = CrawlPlanner(self.foot_names, last.final_footholds, end.com_pos, params,
                               initial_heading=end.heading, start_time=t)
        except ValueError as e:  # e.g. a support triangle too small: keep standing, say why
            self.last_error = str(e)
            self._failed = (self._speed, self._yaw_rate)  # (not tried again until the command changes)
            return
        self.last_error, self._failed = None, None
        self.current = nxt
        self.n_cycles += 1
        self._distance += abs(nxt.params.step_length)

    # ------------------------------------------------------------------ touchdowns (the cycle's)
    def touchdown_candidates(self, t: float) -> list:
        return self.current.touchdown_candidates(t)

    def touchdown_offset(self, foot: str, t: float) -> float:
        return self.current.touchdown_offset(foot, t)

    def touchdown(self, foot: str, t: float, position) -> bool:
        return self.current.touchdown(foot, t, position)
