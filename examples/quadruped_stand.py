"""HyQ stands on its four feet and shifts its centre of mass 5 cm sideways.

Four point contacts (3 force components each, friction pyramids) hold the feet; a CoM task
follows a smooth (quintic) shift to the right, a trunk orientation task keeps the body level,
and a weak posture task takes the directions the other two leave free.

No simulator: with rigid contacts, the controller's q̈ and contact forces f satisfy the model's
dynamics M q̈ + h = Sᵀτ + J_cᵀf with the feet still, so integrating q̈ (semi-implicit Euler,
1 kHz) simulates HyQ under τ on a rigid floor.

    .venv/bin/python examples/quadruped_stand.py [--quick]

Prints "name = value" lines: the CoM's shift and error, Σ f_z against m g, and the final state
with the controller's answer there (q, v, q̈, τ, the feet's forces), which
tests/python/test_examples.py checks with Pinocchio.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                               # s, the control period
SHIFT = np.array([0.0, -0.05, 0.0])     # m, world: to the right
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="half the durations: a 0.5 s shift (CI)")
    scale = 0.5 if parser.parse_args().quick else 1.0
    duration, hold = 1.0 * scale, 0.5 * scale               # s: the shift, then standing still

    robot = wbid.load_robot("hyq")
    controller = wbid.Controller(robot)     # reduced formulation, torque limits on
    com = wbid.CoMTask(kp=100.0, kd=20.0)   # critically damped, ω = 10 rad/s
    trunk = wbid.FrameTask(robot, "trunk", type=wbid.FrameTaskType.Orientation, weight=0.5,
                           kp=100.0, kd=20.0)
    # Weight 1e-3: shifting the CoM with the feet fixed bends every leg away from this posture,
    # and a heavier posture task would hold the CoM back (1e-2: by 0.9 mm).
    posture = wbid.PostureTask(robot, weight=1e-3, kp=10.0, kd=6.0)
    for task in (com, trunk, posture):
        controller.add_task(task)
    for foot in FEET:                       # μ = 0.7, the inner (conservative) pyramid
        controller.add_contact(wbid.PointContact(robot, foot, mu=0.7))

    q = robot.reference_configuration("standing")   # from the SRDF
    v = np.zeros(robot.nv)
    posture.set_reference_from_configuration(q)
    controller.update(q, v)                         # kinematics at q: the CoM, the trunk
    start = controller.state.com
    trunk.set_reference(np.zeros(3), controller.state.frame_rotation(robot.frame_id("trunk")))

    for k in range(int(round((duration + hold) / DT))):
        # Quintic s(x) = 10x³ - 15x⁴ + 6x⁵, x = t / duration: at rest, zero acceleration at both ends.
        x = min(k * DT / duration, 1.0)
        s = x**3 * (10 - 15 * x + 6 * x**2)
        ds = 30 * x**2 * (1 - x) ** 2 / duration            # ds/dt, 0 from x = 1 on
        dds = 60 * x * (1 - x) * (1 - 2 * x) / duration**2
        com.set_reference(start + s * SHIFT, ds * SHIFT, dds * SHIFT)
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed: {solution.message}")
        v = v + DT * solution.qdd                   # semi-implicit Euler: v first, then q
        q = robot.integrate(q, DT * v)  # q ⊕ v dt on the configuration manifold

    # The controller's answer at the final state, printed with it for the tests.
    solution = controller.step(q, v)
    forces = controller.contact_forces()            # {foot: force (N, world)}
    show("com_shift_commanded", SHIFT, "m, world")
    show("com_shift", controller.state.com - start, "m, the CoM's displacement")
    show("com_error", np.linalg.norm(com.error), "m, |c_ref - c| at the end")
    show("sum_fz", sum(f[2] for f in forces.values()), "N, the feet's vertical forces")
    show("m_g", robot.mass * -robot.gravity[2], "N, HyQ's weight")
    for foot in FEET:
        show(f"f_{foot}", forces[foot], "N, world")
    show("q", q)
    show("v", v)
    show("qdd", solution.qdd)
    show("tau", solution.tau)


if __name__ == "__main__":
    main()
