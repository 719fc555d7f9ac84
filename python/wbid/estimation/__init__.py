"""State estimation: what the controller believes instead of the simulator's truth.

* :class:`BaseEstimator` — base pose and twist (and IMU biases, foot positions) from an IMU and
  the leg kinematics of the stance feet: an error-state EKF with the feet in the state
  (Bloesch et al. 2013), :mod:`.ekf`;
* :class:`ContactEstimator` — contact states from the planned stance and the foot forces
  estimated from the joint torques, with hysteresis, :mod:`.contact`;
* :class:`LegKinematics` — foot positions, Jacobians and forces in the base frame (Pinocchio);
* :class:`EstimatedState` — sensors of a :class:`~wbid.sim.MujocoSim` + estimator, for a loop;
* :func:`standing_state` — where an estimate starts on a robot powered on standing.

Sensors: :mod:`wbid.sim.sensors`. Measured accuracy: ``docs/estimation.md``.
"""

from .base_estimator import BaseEstimator
from .contact import ContactEstimator, stance_mask
from .ekf import BaseEKF
from .leg_kinematics import LegKinematics
from .params import ContactParams, EstimatorParams
from .sim_state import EstimatedState, planned_stance
from .standing_start import standing_state

__all__ = [
    "BaseEKF",
    "BaseEstimator",
    "ContactEstimator",
    "ContactParams",
    "EstimatedState",
    "EstimatorParams",
    "LegKinematics",
    "planned_stance",
    "stance_mask",
    "standing_state",
]
