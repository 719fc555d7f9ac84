"""A hand reaching for a point while the robot balances: the goal a stand adds (``wbid reach``).

:class:`Reach` adds a position task on a hand frame to a standing :class:`~wbid.WalkController`,
its target ``offset`` away from where the hand starts (world axes). A target out of reach is
what tells weights from priorities: with weights the hand's pull is traded against the CoM
and trunk tasks and drags the CoM over the soles' edges; with strict priorities (CoM ≻ trunk ≻
hand ≻ posture, docs/hierarchy.md) the hand gets only what the balance leaves it. The joint
position and velocity limits are hard constraints while reaching (an arm stretched as far as it
goes would otherwise run into its stops: the posture task is last).
"""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

import numpy as np

__all__ = ["Reach", "DEFAULT_CLI_OFFSET", "DEFAULT_REACH_OFFSET"]

# m, world: 1.2 m ahead and 0.1 m up from the hand's start, out of reach of Talos and G1.
DEFAULT_REACH_OFFSET = (1.2, 0.0, 0.1)
# m, world: ``wbid reach``'s default, within reach of Talos and G1 without a torque at its limit.
DEFAULT_CLI_OFFSET = (0.25, 0.0, 0.15)


@dataclasses.dataclass(frozen=True)
class Reach:
    """A hand position goal (``run_stand(reach=...)``, ``wbid reach``).

    Attributes:
        frame: the hand frame (default: the robot config's first ``hand_frames``).
        offset: target minus the hand's start position (m, world axes).
        kp, kd: PD gains of the hand's position task (1/s², 1/s): soft, so the hand's
            acceleration stays small when the target is far.
        weight: its weight (with weights; irrelevant with priorities, one task per level).
        limits_horizon: horizon of the hard joint position and velocity limits (s).
        hierarchy_tolerance: with priorities, how far below the levels may move a level's task
            values from their optimum (``ControllerSettings.hierarchy_tolerance``, relative):
            Talos reaching 1.2 m ahead, the legs' tick-to-tick torque jumps fall from 160 N m
            (0, exact) to 13 N m at 1e-3, the CoM moving 0.08 mm instead of 0.07.
    """

    frame: Optional[str] = None
    offset: Sequence[float] = DEFAULT_REACH_OFFSET
    kp: float = 10.0
    kd: float = 6.3
    weight: float = 1.0
    limits_horizon: float = 0.05
    hierarchy_tolerance: float = 1e-3

    def frame_of(self, config) -> str:
        if self.frame is not None:
            return self.frame
        if not config.hand_frames:
            raise ValueError(f"robot {config.name!r} has no hand_frames in its config: give Reach(frame=...)")
        return config.hand_frames[0]

    def joint_limits(self):
        """The controller's hard joint limits while reaching."""
        import wbid

        return wbid.JointLimitSettings(velocity=True, position=True, dt=self.limits_horizon)

    def add_to(self, wc) -> "ReachTracker":
        """Adds the hand task to a started WalkController (after the trunk, before the posture
        when it has priorities); returns the tracker measuring the hand error."""
        import wbid

        frame = self.frame_of(wc.config)
        if not wc.robot.has_frame(frame):
            raise ValueError(f"hand frame {frame!r} is not a frame of {wc.config.name}")
        task = wbid.FrameTask(wc.robot, frame, name="hand", type=wbid.FrameTaskType.Position,
                              weight=self.weight, kp=self.kp, kd=self.kd)
        fid = wc.robot.frame_id(frame)
        target = np.array(wc.ctrl.state.frame_position(fid)) + np.asarray(self.offset, dtype=float)
        task.set_reference(target, np.eye(3))
        if wc.priorities:
            task.priority = wc.trunk_task.priority + 1
            wc.posture_task.priority = task.priority + 1
        wc.ctrl.add_task(task)
        return ReachTracker(wc, fid, target)


@dataclasses.dataclass
class ReachTracker:
    """Distance of the hand to its target, per tick (from the controller's state)."""

    wc: object
    frame_id: int
    target: np.ndarray

    def error(self) -> float:
        return float(np.linalg.norm(np.array(self.wc.ctrl.state.frame_position(self.frame_id)) - self.target))
