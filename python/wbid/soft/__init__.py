"""Soft terrain: compliant contacts (STANCE), online terrain-compliance estimation, experiments.

* :mod:`.controller`: :class:`ContactModel`, :class:`SoftWalkController` (the walk controller
  with rigid or compliant stance contacts), :func:`make_contact`;
* :mod:`.estimator`: per-foot recursive least squares of f = K ε + D ε̇
  (:class:`TerrainEstimator`);
* :mod:`.experiments`: standing / estimation / walking experiments in MuJoCo;
* :mod:`.options`: command-line options (``--terrain``, ``--contact-model``, ``--stiffness``,
  ``--damping``) for ``wbid walk``.
"""

from .controller import ContactModel, SoftWalkController, auto_position_task, make_contact  # noqa: F401
from .estimator import EstimatorParams, FootStiffnessEstimator, TerrainEstimator  # noqa: F401

__all__ = [
    "ContactModel",
    "EstimatorParams",
    "FootStiffnessEstimator",
    "SoftWalkController",
    "TerrainEstimator",
    "auto_position_task",
    "make_contact",
]
