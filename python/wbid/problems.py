"""The reference problems of the tests and benchmarks, built in one place.

- ``hyq_standing``: HyQ (SRDF "standing"), point contacts at the feet, CoM + trunk orientation +
  posture tasks, torque limits.
- ``talos_standing``: Talos (SRDF "half_sitting"), two 6D soles (0.2 m x 0.1 m), CoM + posture.

Each returns ``(robot, controller, q, com_task)`` with the dynamics updated at ``q`` (v = 0) and
the CoM reference at the current CoM.
"""

from __future__ import annotations

import numpy as np

from ._wbid import (
    CoMTask, Controller, ControllerSettings, FormulationType, FrameTask, FrameTaskType, PointContact,
    PostureTask, SurfaceContact,
)
from .loading import load_robot

HYQ_FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
TALOS_SOLES = ["left_sole_link", "right_sole_link"]


def settings(formulation="reduced", solver=None, **fields) -> ControllerSettings:
    """ControllerSettings from a formulation name, a solver name and any other fields."""
    s = ControllerSettings()
    s.formulation = FormulationType.Full if formulation == "full" else FormulationType.Reduced
    if solver is not None:
        s.solver = solver
    for name, value in fields.items():
        if not hasattr(s, name):
            raise AttributeError(f"ControllerSettings has no field '{name}'")
        setattr(s, name, value)
    return s


def _finish(robot, ctrl, q, com):
    ctrl.update(q, np.zeros(robot.nv))
    com.set_reference(ctrl.state.com)
    return robot, ctrl, q, com


def hyq_standing(formulation="reduced", solver=None, n_feet=4, mu=0.7, **fields):
    robot = load_robot("hyq")
    ctrl = Controller(robot, settings(formulation, solver, **fields))
    q = robot.reference_configuration("standing")
    com = CoMTask(weight=1.0, kp=100.0, kd=20.0)
    trunk = FrameTask(robot, "trunk", weight=0.5, type=FrameTaskType.Orientation, kp=100.0, kd=20.0)
    trunk.set_reference(np.zeros(3), np.eye(3))
    posture = PostureTask(robot, weight=1e-2, kp=10.0, kd=6.0)
    posture.set_reference_from_configuration(q)
    for task in (com, trunk, posture):
        ctrl.add_task(task)
    for foot in HYQ_FEET[:n_feet]:
        ctrl.add_contact(PointContact(robot, foot, mu=mu))
    return _finish(robot, ctrl, q, com)


def talos_standing(formulation="reduced", solver=None, n_soles=2, mu=0.7, **fields):
    robot = load_robot("talos")
    ctrl = Controller(robot, settings(formulation, solver, **fields))
    q = robot.reference_configuration("half_sitting")
    com = CoMTask(kp=50.0, kd=14.0)
    posture = PostureTask(robot, weight=1e-2, kp=10.0, kd=6.0)
    posture.set_reference_from_configuration(q)
    ctrl.add_task(com)
    ctrl.add_task(posture)
    for sole in TALOS_SOLES[:n_soles]:
        ctrl.add_contact(SurfaceContact(robot, sole, 0.2, 0.1, mu=mu))
    return _finish(robot, ctrl, q, com)
