"""Glue for a simulation loop: sensors of a :class:`~wbid.sim.MujocoSim` → :class:`BaseEstimator`
→ the (q, v) a controller takes.

In a loop that today reads ``q, v = sim.state()``::

    source = EstimatedState(sim, seed=1)
    source.reset()                        # once, after the sim's initial reset (true start)
    for tick in ...:
        q, v = source.state()             # instead of sim.state()
        ... controller, sim.step(tau) ...
        source.update(ref.stance)         # after every sim.step, with the planned stance
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..sim.sensors import SensorParams, SensorReading, Sensors
from .base_estimator import BaseEstimator
from .contact import StanceLike
from .params import EstimatorParams

__all__ = ["EstimatedState", "planned_stance"]


def planned_stance(walk_controller) -> dict[str, bool]:
    """{foot: in stance} as a :class:`wbid.walk_controller.WalkController` has it (every foot
    that has no swing task): the planner's stance set, after the touchdowns it was told of."""
    return {f: not walk_controller.in_swing(f) for f in walk_controller.feet}


class EstimatedState:
    """Simulated sensors and the base estimator of one simulator.

    Args:
        sim: the simulator (read only through :class:`~wbid.sim.sensors.Sensors`, and for the
            true initial state at :meth:`reset`).
        sensor_params: noise of the sensors (default :class:`SensorParams`).
        estimator_params: filter tuning (default: :meth:`EstimatorParams.from_sensors` of the
            sensor noise, i.e. a filter that knows its sensors' data sheet).
        seed: seed of the sensor noise.

    Attributes: ``sensors``, ``estimator``, ``reading`` (the last :class:`SensorReading`).
    """

    def __init__(self, sim, sensor_params: Optional[SensorParams] = None,
                 estimator_params: Optional[EstimatorParams] = None, seed: int = 0):
        self.sim = sim
        sensor_params = sensor_params if sensor_params is not None else SensorParams()
        if estimator_params is None:
            estimator_params = EstimatorParams.from_sensors(sensor_params)
        self.sensors = Sensors(sim, sensor_params, seed)
        self.estimator = BaseEstimator(sim.config, sim.timestep, estimator_params)
        self.reading: Optional[SensorReading] = None
        self._q: Optional[np.ndarray] = None
        self._v: Optional[np.ndarray] = None

    def reset(self, q: Optional[np.ndarray] = None, v: Optional[np.ndarray] = None,
              contacts=None) -> None:
        """Start the estimate at (q, v), by default the simulator's current (true) state."""
        if q is None:
            q, v = self.sim.state()
        self.estimator.reset(q, v, contacts)
        self._q, self._v = np.array(q, float), (np.zeros(len(q) - 1) if v is None else np.array(v, float))

    def update(self, stance: StanceLike) -> tuple[np.ndarray, np.ndarray]:
        """Read the sensors (call once after every ``sim.step``) and update the estimate."""
        if self._q is None:
            raise RuntimeError("EstimatedState.update before reset()")
        self.reading = self.sensors.read()
        self._q, self._v = self.estimator.update(self.reading, stance)
        return self.state()

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) for the controller: the last estimate (copies), Pinocchio conventions."""
        if self._q is None:
            raise RuntimeError("EstimatedState.state before reset()")
        return self._q.copy(), self._v.copy()

    @property
    def contacts(self) -> dict[str, bool]:
        """The estimated contact state per foot (for touchdown decisions instead of the sim's)."""
        return self.estimator.contacts
