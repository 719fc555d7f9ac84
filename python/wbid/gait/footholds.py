"""Footholds of a dynamic gait (pure numpy): Raibert's heuristic with the capture-point correction.

A foot about to land is placed under its hip as the hip will be at touchdown (moving at the
commanded velocity until then), ahead by half the stance's travel (v_cmd T_st / 2: the foot then
passes under the hip at mid-stance), plus the capture-point correction √(h/g) (v − v_cmd): the
linear inverted pendulum of height h comes to the commanded velocity over a foot placed that far
from the symmetric foothold, so a velocity error (a push) is caught where the foot lands; plus,
turning, ½ √(h/g) (v × ω_cmd) (the centripetal part; MIT Cheetah 3's rule).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

__all__ = ["raibert_foothold"]

GRAVITY = 9.81


def raibert_foothold(hip, velocity, velocity_cmd, stance_duration: float, com_height: float,
                     time_to_touchdown: float = 0.0, yaw_rate_cmd: float = 0.0, ground_height: float = 0.0,
                     max_offset: Optional[float] = None, gravity: float = GRAVITY) -> np.ndarray:
    """The foothold (3, world) of a foot landing in ``time_to_touchdown`` s whose hip is at
    ``hip`` (world) now; ``velocity`` / ``velocity_cmd``: the base's measured and commanded
    horizontal velocities (m/s, world), ``stance_duration`` (s), ``com_height`` h (m);
    ``max_offset`` bounds the foothold's horizontal distance from the hip's touchdown place (the
    leg's reach). Raises ValueError for a non-positive h or a negative duration."""
    if not com_height > 0.0:
        raise ValueError(f"com_height must be > 0 m, got {com_height!r}")
    if stance_duration < 0.0 or time_to_touchdown < 0.0:
        raise ValueError("stance_duration and time_to_touchdown must be >= 0 s")
    v = np.asarray(velocity, dtype=float).reshape(-1)[:2]
    v_cmd = np.asarray(velocity_cmd, dtype=float).reshape(-1)[:2]
    k = math.sqrt(com_height / gravity)
    hip_td = np.asarray(hip, dtype=float).reshape(-1)[:2] + v_cmd * time_to_touchdown
    offset = 0.5 * stance_duration * v_cmd + k * (v - v_cmd) + 0.5 * k * yaw_rate_cmd * np.array([v[1], -v[0]])
    if max_offset is not None:
        n = float(np.linalg.norm(offset))
        if n > max_offset:
            offset *= max_offset / n
    xy = hip_td + offset
    return np.array([xy[0], xy[1], float(ground_height)])
