"""A task written in Python: keep HyQ's trunk above a height while its CoM is asked to go lower.

    .venv/bin/python examples/custom_task.py [--quick] [--no-band]

The task is an inequality on one number, the trunk's height z(q): wbid.PythonTask needs its
error (z itself, bounded below by h_min) and its Jacobian (the z row of the trunk's frame
Jacobian); the base class turns them into acceleration bounds at a 50 ms horizon. At priority 0
it is strict: the CoM task (priority 1) gets what is left. The motion is integrated on the
model's own dynamics (the controller's q̈, semi-implicit Euler at 1 kHz; no simulator).
"""

import argparse

import numpy as np

import wbid
from wbid import problems


class TrunkHeight(wbid.PythonTask):
    """h_min <= z_trunk(q)."""

    def __init__(self, robot, h_min):
        super().__init__(robot, "trunk_height", dim=1, lower=h_min)
        self.frame = robot.frame_id("trunk")

    def error(self, state):
        return state.frame_position(self.frame)[2:]  # the bounded quantity

    def jacobian(self, state):
        return state.frame_jacobian(self.frame)[2:3]  # d z / dq, along v

    def drift(self, state):  # optional (default: finite differences): exact and cheaper
        return state.frame_drift(self.frame)[2:3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="0.3 s instead of 1.5 s")
    ap.add_argument("--no-band", action="store_true", help="without the Python task")
    args = ap.parse_args()

    robot, ctrl, q, com = problems.hyq_standing("reduced", "auto")
    v = np.zeros(robot.nv)
    trunk = robot.frame_id("trunk")
    z0 = ctrl.state.frame_position(trunk)[2]
    h_min = z0 - 0.03  # 3 cm of crouch allowed

    for name in ("com", "trunk", "posture"):  # the walk's tasks below the band
        ctrl.task(name).priority = 1
    com.set_reference(ctrl.state.com - np.array([0.0, 0.0, 0.10]))  # 10 cm down: too far
    if not args.no_band:
        ctrl.add_task(TrunkHeight(robot, h_min), priority=0)

    dt, lowest = 1e-3, z0
    for _ in range(int((0.3 if args.quick else 1.5) / dt)):
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        v = v + dt * sol.qdd  # semi-implicit Euler on the controller's accelerations
        q = robot.integrate(q, dt * v)
        ctrl.update(q, v)
        lowest = min(lowest, ctrl.state.frame_position(trunk)[2])

    print(f"h_min = {h_min:.6f}")
    print(f"trunk_z_start = {z0:.6f}")
    print(f"trunk_z_lowest = {lowest:.6f}")  # the 50 ms horizon lets it overshoot by ≈ 1 mm
    print(f"trunk_z_final = {ctrl.state.frame_position(trunk)[2]:.9f}")
    print("q = " + " ".join(f"{x:.12g}" for x in q))


if __name__ == "__main__":
    main()
