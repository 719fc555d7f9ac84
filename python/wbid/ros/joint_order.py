"""Joint order between wbid (Pinocchio's actuated joints) and a ROS interface, by name.

A ros2_control effort controller (``forward_command_controller``) takes a
``std_msgs/Float64MultiArray`` whose entries follow its ``joints`` parameter; a ``JointState``
names its joints in any order, possibly with more joints than the robot's.
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

__all__ = ["JointOrder"]


class JointOrder:
    """Maps vectors between wbid's joint order ``model_names`` and ``ros_names`` (default: the
    same names, the same order). Raises ValueError for duplicated, missing or unknown names."""

    def __init__(self, model_names: Sequence[str], ros_names: Optional[Sequence[str]] = None):
        self.model_names = tuple(model_names)
        self.ros_names = tuple(ros_names) if ros_names else self.model_names
        for label, names in (("model", self.model_names), ("joint_names", self.ros_names)):
            if len(set(names)) != len(names):
                raise ValueError(f"{label}: duplicated joint names")
        missing = [n for n in self.model_names if n not in self.ros_names]
        unknown = [n for n in self.ros_names if n not in self.model_names]
        if missing or unknown:
            raise ValueError(f"joint_names must name the robot's {len(self.model_names)} actuated joints"
                             + (f"; missing {missing}" if missing else "")
                             + (f"; not the robot's {unknown}" if unknown else ""))
        where = {n: i for i, n in enumerate(self.ros_names)}
        self._to_ros = np.array([self.model_names.index(n) for n in self.ros_names], dtype=int)
        self._to_model = np.array([where[n] for n in self.model_names], dtype=int)
        self._state_names: tuple = ()
        self._state_rows = self._to_model

    def to_ros(self, x) -> np.ndarray:
        """A vector in wbid's order → the ROS order."""
        return np.asarray(x, dtype=float)[self._to_ros]

    def to_model(self, x) -> np.ndarray:
        """A vector in the ROS order → wbid's order."""
        return np.asarray(x, dtype=float)[self._to_model]

    def from_joint_state(self, names: Sequence[str], *fields) -> list:
        """The ``fields`` (position, velocity, effort sequences) of a JointState naming its joints
        ``names`` (any order, extra joints ignored), each in wbid's order. Raises ValueError when a
        robot joint is absent or a field is shorter than the names."""
        names = tuple(names)
        if names != self._state_names:  # (a driver's names rarely change: the rows are kept)
            index = {n: i for i, n in enumerate(names)}
            try:
                self._state_rows = np.array([index[n] for n in self.model_names], dtype=int)
            except KeyError as e:
                raise ValueError(f"JointState has no joint {e.args[0]!r}") from None
            self._state_names = names
        rows = self._state_rows
        out = []
        for f in fields:
            a = np.asarray(f, dtype=float)
            if a.shape[0] != len(names):
                raise ValueError(f"JointState field of {a.shape[0]} values for {len(names)} names")
            out.append(a[rows])
        return out
