"""Talos balances on its two soles and sways its centre of mass towards the left foot.

Each sole is a SurfaceContact: a 0.2 m x 0.1 m rectangle whose corners carry a force each, each in
its friction pyramid, so the centre of pressure (CoP) cannot leave the sole. A CoM task follows
the sway, a torso orientation task keeps the trunk upright, a weak posture task holds the joints
the two leave free. No simulator: with rigid soles the controller's q̈ satisfies the dynamics
M q̈ + h = Sᵀτ + J_cᵀf with the soles still, so integrating it (semi-implicit Euler, 1 kHz)
simulates Talos under τ on a rigid floor.

    .venv/bin/python examples/humanoid_balance.py [--quick]

Prints "name = value" lines: the CoM's error, each sole's CoP and wrench, and the final state with
the controller's answer there (q, v, q̈, τ), which tests/python/test_examples.py checks with Pinocchio.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                                   # s, the control period
SWAY, PERIOD = 0.04, 2.0                    # m (the feet are 0.17 m apart), s
LEFT = np.array([0.0, 1.0, 0.0])            # the sway's direction (world)
SOLES = {"left": "left_sole_link", "right": "right_sole_link"}
LENGTH, WIDTH = 0.2, 0.1                    # m, each sole's rectangle around its frame


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s (half a sway) instead of 3 (CI)")
    seconds = 1.0 if parser.parse_args().quick else 3.0

    robot = wbid.load_robot("talos")
    controller = wbid.Controller(robot)             # reduced formulation, torque limits on
    com = wbid.CoMTask(kp=100.0, kd=20.0)           # critically damped, ω = 10 rad/s
    torso = wbid.FrameTask(robot, "torso_2_link", type=wbid.FrameTaskType.Orientation, kp=100.0, kd=20.0)
    # No angular momentum damping (MomentumTask): the feet fixed, the legs lag the CoM and this sway
    # carries up to 0.65 kg m²/s about x; damping it (weight 0.1) costs 1.2 mm of CoM and 3° of yaw.
    posture = wbid.PostureTask(robot, weight=1e-3, kp=10.0, kd=6.3)
    for task in (com, torso, posture):
        controller.add_task(task)
    for sole in SOLES.values():
        controller.add_contact(wbid.SurfaceContact(robot, sole, LENGTH, WIDTH, mu=0.7))

    q, v = robot.reference_configuration("half_sitting"), np.zeros(robot.nv)   # from the SRDF
    posture.set_reference_from_configuration(q)
    controller.update(q, v)
    start = controller.state.com                    # the CoM and the torso's rotation at q
    torso.set_reference(np.zeros(3), controller.state.frame_rotation(robot.frame_id("torso_2_link")))

    def cop(side):  # in the sole's frame, from its wrench (world axes, about the frame's origin)
        R = controller.state.frame_rotation(robot.frame_id(SOLES[side]))
        wrench = controller.contact_force(SOLES[side])
        f, m = R.T @ wrench[:3], R.T @ wrench[3:]
        return np.array([-m[1] / f[2], m[0] / f[2]])  # m = p × f with p = (x, y, 0)

    w = 2 * np.pi / PERIOD
    com_error_max, cop_max = 0.0, {side: np.zeros(2) for side in SOLES}
    for k in range(int(round(seconds / DT))):
        t = k * DT                      # y = SWAY (1 - cos ωt) / 2: starts at rest
        y, dy, ddy = SWAY / 2 * np.array([1 - np.cos(w * t), w * np.sin(w * t), w**2 * np.cos(w * t)])
        com.set_reference(start + y * LEFT, dy * LEFT, ddy * LEFT)
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed: {solution.message}")
        com_error_max = max(com_error_max, float(np.linalg.norm(com.error)))
        cop_max = {side: np.maximum(cop_max[side], np.abs(cop(side))) for side in SOLES}
        v = v + DT * solution.qdd                   # semi-implicit Euler: v first, then q
        q = robot.integrate(q, DT * v)  # q ⊕ v dt on the configuration manifold

    # The controller's answer at the final state, printed with it for the tests.
    solution = controller.step(q, v)
    show("com_offset", com.position_reference - start, "m, world: the reference, from the start")
    show("com_error", np.linalg.norm(com.error), "m, |c_ref - c| at the end")
    show("com_error_max", com_error_max, "m, over the run")
    show("sole_size", [LENGTH, WIDTH], "m")
    for side, sole in SOLES.items():
        show(f"cop_{side}", cop(side), "m, in the sole's frame, at the end")
        show(f"cop_max_{side}", cop_max[side], "m, max |x|, |y| over the run")
        show(f"wrench_{side}", controller.contact_force(sole), "N, N m: world axes, about the sole frame")
    for name, value in (("q", q), ("v", v), ("qdd", solution.qdd), ("tau", solution.tau)):
        show(name, value)


if __name__ == "__main__":
    main()
