"""Chapter 4, the floating base: six rows of the dynamics that no joint torque enters.

A legged robot's configuration starts with the pose of its trunk, six coordinates no motor
drives. Its dynamics M q̈ + h = Sᵀτ (+ J_cᵀ f) has nv = na + 6 rows, and Sᵀ = [0; I] puts the
torques in the last na only: the first six, the base rows, say how the whole body moves under
gravity and the contact forces alone. They are Newton's and Euler's laws of the robot as one
body: Σf = m (c̈ − g) and Σ (p_i − c) × f_i = L̇ (L: the angular momentum about the CoM).

The script shows it three ways on HyQ (nv = 18, na = 12; and Talos, nv = 38, for the first):

1. Whatever τ, without contacts the CoM accelerates at exactly g: q̈ = M⁻¹(Sᵀτ − h) for random
   torques, and with the joints held still the base rows give the base free fall.
2. A controller without contacts (CoM, trunk and posture tasks, nothing under the feet) cannot
   hold the CoM either: its best answer lets it fall, ½ g t² (integrated over 0.25 s).
3. With the feet's forces as decision variables the same tasks hold HyQ and sway its CoM; the
   base rows of the answer are checked as Newton–Euler (forces and moments about the CoM).

The motions integrate the controller's q̈ (semi-implicit Euler, 1 kHz) on the model's own
dynamics; with contacts the feet are rigid (J_c q̈ + J̇_c q̇ = 0), so no simulator is needed.

    .venv/bin/python examples/tutorial/04_floating_base.py [--quick] [--plot PATH]

Prints "name = value" lines; tests/python/test_tutorial_contacts.py checks them with Pinocchio.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                                       # s, the control period
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
SWAY = np.array([0.0, 0.04, 0.015])             # m: 4 cm to the left, 1.5 cm up and down
PERIOD = 1.0                                    # s


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def com_acceleration(state, qdd):
    """c̈ = J_com q̈ + J̇_com q̇ (world)."""
    return state.com_jacobian @ qdd + state.com_drift


def model_at(robot, q, v):
    """The robot's kinematics and dynamics at (q, v): a controller's state (M, h, CoM, ...)."""
    controller = wbid.Controller(robot)
    controller.update(q, v)
    return controller.state


def random_torques(robot, q, rng, count=100):
    """CoM accelerations for random torques within the effort limits, no contact (section 1).
    Returns the largest |c̈ − g| and one sample (τ, c̈) for the tests."""
    v = np.zeros(robot.nv)
    v[6:] = rng.uniform(-1, 1, robot.na)          # the legs moving too: Coriolis terms in h
    state = model_at(robot, q, v)
    M, h = state.M, state.h
    g = np.asarray(robot.gravity)
    worst = 0.0
    for _ in range(count):
        tau = rng.uniform(-1, 1, robot.na) * np.asarray(robot.effort_limit)
        rhs = -h.copy()
        rhs[6:] += tau                          # Sᵀτ: nothing on the six base rows
        qdd = np.linalg.solve(M, rhs)           # forward dynamics, no contact
        worst = max(worst, np.abs(com_acceleration(state, qdd) - g).max())
    return worst, q, v, tau, com_acceleration(state, qdd)


def make_controller(robot, q, contacts):
    """CoM, trunk orientation and posture tasks; the four feet as point contacts if asked."""
    controller = wbid.Controller(robot)         # reduced formulation, torque limits on
    com = wbid.CoMTask(kp=100.0, kd=20.0)       # critically damped, ω = 10 rad/s
    trunk = wbid.FrameTask(robot, "trunk", type=wbid.FrameTaskType.Orientation, weight=0.5,
                           kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=1e-3, kp=10.0, kd=6.0)
    for task in (com, trunk, posture):
        controller.add_task(task)
    if contacts:
        for foot in FEET:                       # μ = 0.7, the inner (conservative) pyramid
            controller.add_contact(wbid.PointContact(robot, foot, mu=0.7))
    posture.set_reference_from_configuration(q)
    controller.update(q, np.zeros(robot.nv))
    trunk.set_reference(np.zeros(3), controller.state.frame_rotation(robot.frame_id("trunk")))
    return controller, com


def run(robot, q0, seconds, contacts):
    """Integrates the controller's q̈ from rest at q0; the CoM reference sways (with contacts)
    or stays (without). Returns the log and the final state with the answer there."""
    controller, com = make_controller(robot, q0, contacts)
    start = controller.state.com
    q, v = q0.copy(), np.zeros(robot.nv)
    w = 2 * np.pi / PERIOD
    log = {k: [] for k in ("t", "com", "com_ref", "sum_f", "m_acc", "moment", "ldot")}
    m, g = robot.mass, np.asarray(robot.gravity)
    for k in range(int(round(seconds / DT)) + 1):
        t = k * DT
        if contacts:     # c_ref = c0 + SWAY (1 − cos ωt)/2: starts at rest
            com.set_reference(start + SWAY * (1 - np.cos(w * t)) / 2, SWAY * w * np.sin(w * t) / 2,
                              SWAY * w**2 * np.cos(w * t) / 2)
        else:            # hold the CoM where it is
            com.set_reference(start)
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed at t = {t:.3f} s: {solution.message}")
        state = controller.state
        c = state.com
        forces = controller.contact_forces()             # {foot: force (N, world)}
        # Newton–Euler from wbid's centroidal momentum: ḣ = A_g q̈ + Ȧ_g q̇ ([linear; angular]).
        hdot = state.centroidal_map @ solution.qdd + state.centroidal_drift
        moment = sum((np.cross(state.frame_position(robot.frame_id(f)) - c, forces[f]) for f in forces),
                     np.zeros(3))
        log["t"].append(t)
        log["com"].append(c)
        log["com_ref"].append(np.array(com.position_reference))
        log["sum_f"].append(sum(forces.values(), np.zeros(3)))
        log["m_acc"].append(m * (com_acceleration(state, solution.qdd) - g))   # = ḣ_lin − m g
        log["moment"].append(moment)
        log["ldot"].append(hdot[3:])
        if k * DT >= seconds - 1e-12:
            break
        v = v + DT * solution.qdd                  # semi-implicit Euler: v first, then q
        q = robot.integrate(q, DT * v)
    log = {k: np.array(x) for k, x in log.items()}
    return controller, solution, q, v, log


def plot(free, held, robot, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = -robot.gravity[2]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    t = free["t"]
    ax[0].plot(t, 100 * (free["com"][:, 2] - free["com"][0, 2]), lw=2, label="no contact: controller's best")
    ax[0].plot(t, -100 * 0.5 * g * t**2, "k--", lw=1, label="free fall −½ g t²")
    t = held["t"]
    ax[0].plot(t, 100 * (held["com"][:, 2] - held["com"][0, 2]), lw=2, label="4 feet, f in the QP")
    ax[0].plot(t, 100 * (held["com_ref"][:, 2] - held["com_ref"][0, 2]), ":", color="gray", label="its reference")
    ax[0].set(xlabel="t (s)", ylabel="CoM height change (cm)", title="Holding the CoM up")
    ax[0].legend(fontsize=7)
    for i, (name, c) in enumerate((("x", "C0"), ("y", "C1"), ("z", "C2"))):
        ax[1].plot(t, held["sum_f"][:, i], color=c, lw=2.5, alpha=0.5, label=f"Σf_{name}")
        ax[1].plot(t, held["m_acc"][:, i], "k:", lw=1)
    ax[1].plot([], [], "k:", label="m (c̈ − g)")
    ax[1].set(xlabel="t (s)", ylabel="N", title="Newton: base rows, forces")
    ax[1].legend(fontsize=7)
    for i, (name, c) in enumerate((("x", "C0"), ("y", "C1"), ("z", "C2"))):
        ax[2].plot(t, held["moment"][:, i], color=c, lw=2.5, alpha=0.5, label=f"Σ(p−c)×f, {name}")
        ax[2].plot(t, held["ldot"][:, i], "k:", lw=1)
    ax[2].plot([], [], "k:", label="L̇ (about the CoM)")
    ax[2].set(xlabel="t (s)", ylabel="N m", title="Euler: base rows, moments")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter motions (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    args = parser.parse_args()
    fall_time, sway_time = (0.15, 0.6) if args.quick else (0.25, 1.5)
    rng = np.random.default_rng(4)

    # 1. No τ changes the CoM's acceleration without contacts: it is g, whatever the torques.
    hyq = wbid.load_robot("hyq")
    for name, robot, pose in (("hyq", hyq, "standing"), ("talos", wbid.load_robot("talos"), "half_sitting")):
        worst, q, v, tau, acc = random_torques(robot, robot.reference_configuration(pose), rng)
        show(f"{name}_nv", robot.nv)
        show(f"{name}_na", robot.na, "the torques: nv − 6")
        show(f"{name}_com_acc_dev_max", worst, "m/s², max |c̈ − g| over 100 random τ (within the limits)")
        show(f"{name}_sample_q", q)
        show(f"{name}_sample_v", v)
        show(f"{name}_sample_tau", tau)
        show(f"{name}_sample_com_acc", acc, "m/s², for that τ: g")

    # The joints held still (q̈_j = 0, at rest): the base rows M_bb q̈_b = −h_b alone fix the
    # base's acceleration, and it is the free fall: gravity in the base's axes, no rotation.
    q0 = hyq.reference_configuration("standing")
    state = model_at(hyq, q0, np.zeros(hyq.nv))
    qdd_base = np.linalg.solve(state.M[:6, :6], -state.h[:6])
    show("hyq_qdd_base_joints_held", qdd_base, "[linear (base axes); angular], the free fall")

    # 2. The controller without contacts: every task is a least-squares wish, the base rows are
    # hard; the CoM task asks for c̈ = 0 and gets g.
    ctrl, sol, q, v, free = run(hyq, q0, fall_time, contacts=False)
    show("no_contact_qp_ok", float(sol.ok), "the QP has a solution ...")
    show("no_contact_com_acc", com_acceleration(ctrl.state, sol.qdd), "m/s², ... in which the CoM falls")
    show("no_contact_time", fall_time, "s")
    show("no_contact_com_drop", free["com"][0, 2] - free["com"][-1, 2], "m")
    show("free_fall_drop", 0.5 * -hyq.gravity[2] * fall_time * (fall_time + DT),
         "m, ½ g T (T + dt): the free fall under semi-implicit Euler")
    show("no_contact_q", q)
    show("no_contact_v", v)
    show("no_contact_qdd", sol.qdd)
    show("no_contact_tau", sol.tau)

    # 3. With the four feet's forces as variables: the same tasks, and the CoM sways.
    ctrl, sol, q, v, held = run(hyq, q0, sway_time, contacts=True)
    forces = ctrl.contact_forces()
    error = np.linalg.norm(held["com"] - held["com_ref"], axis=1)
    show("contact_com_error_max", error.max(), "m, |c − c_ref| over the sway")
    show("contact_newton_residual_max", np.abs(held["sum_f"] - held["m_acc"]).max(),
         "N, |Σf − m (c̈ − g)| over the sway (wbid's own state)")
    show("contact_euler_residual_max", np.abs(held["moment"] - held["ldot"]).max(),
         "N m, |Σ(p − c) × f − L̇| over the sway")
    show("contact_sum_f", held["sum_f"][-1], "N, at the end")
    show("m_g", hyq.mass * -hyq.gravity[2], "N, HyQ's weight")
    show("q", q)
    show("v", v)
    show("qdd", sol.qdd)
    show("tau", sol.tau)
    for foot in FEET:
        show(f"f_{foot}", forces[foot], "N, world")
    if args.plot:
        plot(free, held, hyq, args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
