"""A Panda arm reaches for a point with its hand, within its torque and joint limits.

Task-space inverse dynamics: a position task pulls the hand (frame panda_hand_tcp) to a target
0.41 m away; a weak posture task chooses one of the arm's many ways of getting there (9 joints,
fingers included, for 3 task coordinates). The URDF's torque limits are hard constraints of the QP
(on by default), and so are the joint position and velocity limits here.

No simulator: the controller's q̈ satisfies the model's own dynamics M(q) q̈ + h(q, q̇) = τ, so
integrating it (semi-implicit Euler, 1 kHz) simulates the arm under the torques τ.

    .venv/bin/python examples/arm_reach.py [--quick]

Prints "name = value" lines: the hand's error, the largest |τ|/limit, and the final state with the
controller's answer there (q, v, q̈, τ), which tests/python/test_examples.py checks with Pinocchio.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                                # s, the control period
OFFSET = np.array([0.2, 0.3, -0.2])      # m, world axes: target = the hand's start + OFFSET
HAND = "panda_hand_tcp"


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s instead of 2 (CI)")
    seconds = 1.0 if parser.parse_args().quick else 2.0

    robot = wbid.load_robot("panda")     # a fixed base: q and v are the 9 joints
    settings = wbid.ControllerSettings()
    # Velocity (q̇ + dT q̈) and position limits over dT = 50 ms: the step target asks the hand for
    # 41 m/s² at the start, and without them a joint would reach 1.4x its velocity limit (with
    # them, that limit binds). Torque limits are on by default.
    settings.joint_limits = wbid.JointLimitSettings(velocity=True, position=True, dt=0.05)
    controller = wbid.Controller(robot, settings)

    # kp = 100, kd = 20: critically damped (ω = 10 rad/s), the hand within 1 % of the way in 0.75 s.
    hand = wbid.FrameTask(robot, HAND, type=wbid.FrameTaskType.Position, kp=100.0, kd=20.0)
    # Weight 1e-4: enough to fix the redundant directions, too little to pull the hand away.
    posture = wbid.PostureTask(robot, weight=1e-4, kp=10.0, kd=6.3)
    controller.add_task(hand)
    controller.add_task(posture)

    q = robot.reference_configuration("default")   # from the SRDF
    v = np.zeros(robot.nv)
    posture.set_reference_from_configuration(q)
    controller.update(q, v)                         # kinematics at q, to read the hand's start
    hand_id = robot.frame_id(HAND)
    start = controller.state.frame_position(hand_id)
    target = start + OFFSET
    hand.set_reference(target)                      # a step: the PD gains shape the motion

    limit = robot.effort_limit
    tau_ratio_max = 0.0
    for _ in range(int(round(seconds / DT))):
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed: {solution.message}")
        tau_ratio_max = max(tau_ratio_max, float(np.max(np.abs(solution.tau) / limit)))
        v = v + DT * solution.qdd                   # semi-implicit Euler: v first, then q
        q = q + DT * v                              # (every joint is 1-DoF: q and v align)

    # The controller's answer at the final state, printed with it for the tests.
    solution = controller.step(q, v)
    error = np.linalg.norm(controller.state.frame_position(hand_id) - target)
    show("hand_start", start, "m, world")
    show("target", target, "m, world")
    show("hand_error", error, "m, |hand - target| at the end")
    show("tau_ratio_max", tau_ratio_max, "max over the run of |tau| / effort limit")
    show("q", q)
    show("v", v)
    show("qdd", solution.qdd)
    show("tau", solution.tau)


if __name__ == "__main__":
    main()
