"""Chapter 5, inverse dynamics in contact: rigid feet, friction pyramids, and the force weighting W.

With contacts the QP chooses q̈, τ and the feet's forces f together:

    min  Σ_tasks w ‖A q̈ − b‖² + fᵀ W f
    s.t. M q̈ + h = Sᵀτ + J_cᵀ f          (dynamics)
         J_c q̈ + J̇_c q̇ = 0               (rigid contacts: the feet do not accelerate)
         f in the friction pyramids        (|f·t1|, |f·t2| <= μ' f·n at every foot)

Four feet give 12 force components for the 6 Newton–Euler rows of the base: 6 directions of
internal forces that the motion does not fix, and fᵀ W f picks one. wbid offers three W
(ControllerSettings.force_weighting): Identity (the least ‖f‖), Matrix (one 3x3 W per contact
point, Controller.force_regularization.set_matrix) and MinimizeTorques (‖τ‖² instead).

The script compares them on HyQ standing on a 15° slope (front feet higher, the trunk parallel
to it) while its CoM shifts 4 cm sideways. At every tick the same state goes to three
controllers that differ only in W; the identity's q̈ is integrated (semi-implicit Euler, 1 kHz,
rigid feet: no simulator). The custom W makes a horizontal newton cost 10 times a vertical one.
Then a friction pyramid at work: on flat ground with μ = 0.1, a CoM shift that asks for more
sideways acceleration than friction can give.

    .venv/bin/python examples/tutorial/05_contacts.py [--quick] [--plot PATH]

Prints "name = value" lines; tests/python/test_tutorial_contacts.py checks them with Pinocchio
(dynamics, feet still, each W's force distribution as the minimiser it should be) and with the
pyramid's inequalities.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                                       # s, the control period
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
SLOPE = np.radians(15.0)                        # rad, uphill along +x
MU = 0.7
CUSTOM_W = np.diag([10.0, 10.0, 1.0])           # world axes: horizontal force components cost 10x
WEIGHTINGS = ("identity", "custom", "min_torque")


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def rot_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def quat_from_matrix(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix (Pinocchio's order in q)."""
    w = 0.5 * np.sqrt(max(0.0, 1.0 + np.trace(R)))
    x = 0.5 * np.copysign(np.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])), R[2, 1] - R[1, 2])
    y = 0.5 * np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])), R[0, 2] - R[2, 0])
    z = 0.5 * np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])), R[1, 0] - R[0, 1])
    return np.array([x, y, z, w])


def quat_to_matrix(quat):
    x, y, z, w = quat
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def on_slope(robot, angle):
    """HyQ's standing configuration turned about y so that its feet lie on a slope rising
    along +x (front feet higher); returns q and the slope's normal (world)."""
    R = rot_y(-angle)
    q = robot.reference_configuration("standing")
    q[:3] = R @ q[:3]
    q[3:7] = quat_from_matrix(R @ quat_to_matrix(q[3:7]))
    return q, R @ np.array([0.0, 0.0, 1.0])


def make_controller(robot, q, weighting, normal, mu):
    """CoM, trunk orientation and posture tasks, four point contacts with the ground's normal."""
    settings = wbid.ControllerSettings()
    if weighting == "min_torque":
        settings.force_weighting = wbid.ForceWeighting.MinimizeTorques
    controller = wbid.Controller(robot, settings)   # reduced formulation, torque limits on
    if weighting == "custom":
        controller.force_regularization.set_matrix(CUSTOM_W)   # selects ForceWeighting.Matrix
    com = wbid.CoMTask(kp=100.0, kd=20.0)
    trunk = wbid.FrameTask(robot, "trunk", type=wbid.FrameTaskType.Orientation, weight=0.5,
                           kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=1e-3, kp=10.0, kd=6.0)
    for task in (com, trunk, posture):
        controller.add_task(task)
    for foot in FEET:      # the inner pyramid (4 facets, μ' = μ cos 45°) around the normal
        controller.add_contact(wbid.PointContact(robot, foot, mu=mu, normal=normal))
    posture.set_reference_from_configuration(q)
    controller.update(q, np.zeros(robot.nv))
    trunk.set_reference(np.zeros(3), controller.state.frame_rotation(robot.frame_id("trunk")))
    return controller, com


def quintic(t, duration):
    """s, ds/dt, d²s/dt² of s(x) = 10x³ − 15x⁴ + 6x⁵, x = t / duration (at rest at both ends)."""
    x = min(t / duration, 1.0)
    return (x**3 * (10 - 15 * x + 6 * x**2), 30 * x**2 * (1 - x) ** 2 / duration,
            60 * x * (1 - x) * (1 - 2 * x) / duration**2)


def tangents(n):
    """The pyramid's tangents t1, t2 for a normal n (wbid's tangent_basis: x projected first)."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = a - a.dot(n) * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def friction_use(force, n):
    """|f_t| / f_n, the fraction of μ a force uses."""
    t1, t2 = tangents(n)
    return np.hypot(force @ t1, force @ t2) / (force @ n)


def weightings(robot, duration, hold):
    """The slope: three W at the same states along the identity's motion."""
    q, normal = on_slope(robot, SLOPE)
    controllers = {w: make_controller(robot, q, w, normal, MU) for w in WEIGHTINGS}
    q0, v = q.copy(), np.zeros(robot.nv)
    start = controllers["identity"][0].state.com
    shift = np.array([0.0, 0.04, 0.0])
    log = {"t": [], "com": [], "com_ref": []}
    for w in WEIGHTINGS:
        log[f"fn_{w}"], log[f"use_{w}"], log[f"tau_{w}"] = [], [], []
    steps = int(round((duration + hold) / DT))
    for k in range(steps + 1):
        s, ds, dds = quintic(k * DT, duration)
        answers = {}
        for w, (controller, com) in controllers.items():
            com.set_reference(start + s * shift, ds * shift, dds * shift)
            solution = controller.step(q, v)
            if not solution.ok:
                raise SystemExit(f"the QP ({w}) failed at t = {k * DT:.3f} s: {solution.message}")
            forces = controller.contact_forces()
            answers[w] = (solution, forces)
            log[f"fn_{w}"].append([forces[f] @ normal for f in FEET])
            log[f"use_{w}"].append([friction_use(forces[f], normal) for f in FEET])
            log[f"tau_{w}"].append(np.linalg.norm(solution.tau))
        log["t"].append(k * DT)
        log["com"].append(controllers["identity"][0].state.com)
        log["com_ref"].append(start + s * shift)
        if k == steps:
            break
        v = v + DT * answers["identity"][0].qdd        # the identity's motion
        q = robot.integrate(q, DT * v)
    log = {k: np.array(x) for k, x in log.items()}
    return q0, q, v, normal, answers, log, controllers


def flat_ground_custom(robot):
    """On flat ground the custom W gives the identity's forces: max |Δf| (N) at the standing state."""
    q = robot.reference_configuration("standing")
    forces = {}
    for w in ("identity", "custom"):
        controller, com = make_controller(robot, q, w, np.array([0.0, 0.0, 1.0]), MU)
        com.set_reference(controller.state.com)
        controller.step(q, np.zeros(robot.nv))
        forces[w] = np.concatenate([controller.contact_forces()[f] for f in FEET])
    return q, forces


def friction_limit(robot, mu, duration, hold):
    """Flat ground, μ small: a 5 cm sideways CoM shift in `duration` needs more |c̈_y| than the
    pyramids allow. Returns the log and the tick where the tangential force is largest."""
    q = robot.reference_configuration("standing")
    normal = np.array([0.0, 0.0, 1.0])
    controller, com = make_controller(robot, q, "identity", normal, mu)
    v = np.zeros(robot.nv)
    start = controller.state.com
    shift = np.array([0.0, 0.05, 0.0])
    log = {k: [] for k in ("t", "com", "com_ref", "acc_ref", "ratio", "friction_rows")}
    worst = None
    for k in range(int(round((duration + hold) / DT))):
        s, ds, dds = quintic(k * DT, duration)
        com.set_reference(start + s * shift, ds * shift, dds * shift)
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed at t = {k * DT:.3f} s: {solution.message}")
        forces = controller.contact_forces()
        total = sum(forces.values(), np.zeros(3))
        active = [a.block for a in controller.active_constraints() if a.block.startswith("friction:")]
        log["t"].append(k * DT)
        log["com"].append(controller.state.com)
        log["com_ref"].append(start + s * shift)
        log["acc_ref"].append(dds * shift[1])
        log["ratio"].append(total[1] / total[2])
        log["friction_rows"].append(len(active))
        if worst is None or abs(log["ratio"][-1]) > abs(worst[0]):
            worst = (log["ratio"][-1], {f: forces[f].copy() for f in FEET}, len(active))
        v = v + DT * solution.qdd
        q = robot.integrate(q, DT * v)
    return {k: np.array(x) for k, x in log.items()}, worst


def plot(log, limit, mu_inner, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 6.6))
    t = log["t"]
    styles = {"identity": "-", "custom": "--", "min_torque": ":"}
    labels = {"identity": "W = I", "custom": "W = diag(10, 10, 1)", "min_torque": "min ‖τ‖"}
    x = np.arange(len(FEET))
    for j, w in enumerate(WEIGHTINGS):
        ax[0, 0].bar(x + (j - 1) * 0.27, log[f"use_{w}"][-1], 0.27, color=f"C{j}", label=labels[w])
    ax[0, 0].axhline(np.tan(SLOPE), color="k", lw=0.8, ls="--")
    ax[0, 0].text(-0.45, np.tan(SLOPE) + 0.01, "tan 15°", fontsize=7)
    ax[0, 0].set_xticks(x, FEET)
    ax[0, 0].set(ylabel="|f_t| / f_n", title="15° slope, CoM 4 cm sideways: friction used per foot (end)")
    ax[0, 0].legend(fontsize=7)
    for j, w in enumerate(WEIGHTINGS):
        ax[0, 1].plot(t, log[f"use_{w}"].max(axis=1), styles[w], color=f"C{j}", lw=1.5, label=labels[w])
    ax[0, 1].axhline(np.tan(SLOPE), color="k", lw=0.8, ls="--")
    ax[0, 1].text(t[0], np.tan(SLOPE) + 0.005, "tan 15°: the least any W can use", fontsize=7)
    ax[0, 1].set_ylim(0.2, None)
    ax[0, 1].set(xlabel="t (s)", ylabel="max over the feet of |f_t| / f_n",
                 title="Friction used, the most-used foot")
    ax[0, 1].legend(fontsize=7)
    for j, w in enumerate(WEIGHTINGS):
        ax[1, 0].plot(t, log[f"tau_{w}"], styles[w], color=f"C{j}", lw=1.5, label=labels[w])
    ax[1, 0].set(xlabel="t (s)", ylabel="‖τ‖ (N m)", title="Joint torques, same states")
    ax[1, 0].legend(fontsize=7)
    t = limit["t"]
    ax[1, 1].plot(t, limit["ratio"], color="C3", lw=1.5, label="Σf_y / Σf_z")
    ax[1, 1].plot(t, limit["acc_ref"] / 9.81, color="gray", lw=1, label="c̈_y,des / g (what the shift asks)")
    for sign in (1, -1):
        ax[1, 1].axhline(sign * mu_inner, color="k", lw=0.8, ls="--")
    ax[1, 1].text(t[-1], mu_inner + 0.01, "μ cos 45°", fontsize=7, ha="right")
    ax[1, 1].set(xlabel="t (s)", ylabel="ratio", title="Flat floor, μ = 0.1: the pyramids bind")
    ax[1, 1].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter motions (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    args = parser.parse_args()
    duration, hold = (0.5, 0.25) if args.quick else (1.0, 0.5)
    robot = wbid.load_robot("hyq")

    # 1. Three W on the slope, the same states.
    q0, q, v, normal, answers, log, controllers = weightings(robot, duration, hold)
    show("slope_deg", np.degrees(SLOPE))
    show("slope_normal", normal, "world")
    show("mu", MU)
    show("custom_W", CUSTOM_W.ravel(), "3x3, row-major, world axes")
    show("q0", q0, "standing on the slope")
    show("q", q, "the final state")
    show("v", v)
    show("com_shift", log["com"][-1] - log["com"][0], "m")
    show("com_error_max", np.linalg.norm(log["com"] - log["com_ref"], axis=1).max(), "m")
    for w in WEIGHTINGS:
        solution, forces = answers[w]
        show(f"{w}_qdd", solution.qdd)
        show(f"{w}_tau", solution.tau)
        show(f"{w}_tau_norm", np.linalg.norm(solution.tau), "N m, at the final state")
        for foot in FEET:
            show(f"{w}_f_{foot}", forces[foot], "N, world")
        show(f"{w}_friction_use_max", log[f"use_{w}"][-1].max(), "|f_t|/f_n, the most any foot uses")
        show(f"{w}_friction_use_max_run", log[f"use_{w}"].max(), "... over the run")
        show(f"{w}_tau_norm_mean_run", log[f"tau_{w}"].mean(), "N m, over the run")
        if w != "identity":
            show(f"{w}_fn_minus_identity_max", np.abs(log[f"fn_{w}"] - log["fn_identity"]).max(),
                 "N, normal forces against the identity's, over the run")
    show("tan_slope", np.tan(SLOPE), "the least friction use any distribution has at rest")

    # On flat ground the custom W changes nothing: the feet being level, the moments about the
    # CoM are balanced by the normal forces alone, and horizontal components only add cost.
    qf, flat = flat_ground_custom(robot)
    show("flat_q", qf)
    show("flat_identity_f", flat["identity"], "N, the 4 feet stacked")
    show("flat_custom_f", flat["custom"])
    show("flat_custom_minus_identity_max", np.abs(flat["custom"] - flat["identity"]).max(), "N")

    # 2. The friction pyramids bind.
    mu_low = 0.1
    limit, (ratio, forces, rows) = friction_limit(robot, mu_low, 0.3, 0.4 if args.quick else 0.7)
    show("low_mu", mu_low)
    show("low_mu_inner", mu_low * np.cos(np.pi / 4), "μ' = μ cos(π/4): the inner pyramid's facets")
    show("low_mu_asked_acc_max", np.abs(limit["acc_ref"]).max(), "m/s², the shift's peak c̈_y")
    show("low_mu_ratio_max", abs(ratio), "max |Σf_y| / Σf_z")
    show("low_mu_friction_rows", rows, "active pyramid rows then")
    for foot in FEET:
        show(f"low_mu_f_{foot}", forces[foot], "N, world, at that tick")
    show("low_mu_com_lag_max", np.abs(limit["com"][:, 1] - limit["com_ref"][:, 1]).max(), "m")
    if args.plot:
        plot(log, limit, mu_low * np.cos(np.pi / 4), args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
