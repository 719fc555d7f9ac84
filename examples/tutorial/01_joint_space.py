"""Tutorial 1: joint-space inverse dynamics on the Panda arm, as least squares, as a QP, in MuJoCo.

The lecture's first controller: the computed torque τ = M(q) q̈_des + h(q, q̇) with the PD
reference q̈_des = q̈_ref + Kp (q_ref − q) + Kd (q̇_ref − q̇). Written as an optimisation over
y = (q̈, τ),

    min ‖q̈ − q̈_des‖²   subject to   M q̈ + h = τ,

its answer is that same τ: this script computes it four ways at one state (a KKT system in numpy,
wbid's reduced and full formulations, Pinocchio's RNEA), then tracks a joint trajectory with wbid
in MuJoCo, starting 0.1 rad off it, and compares the error with the one of the designed linear
error dynamics ë + Kd ė + Kp e = 0.

    .venv/bin/python examples/tutorial/01_joint_space.py [--quick] [--plot PATH]

Prints "name = value" lines (tests/python/test_tutorial_arm.py checks them with Pinocchio and
with the closed-form error dynamics).
"""

import argparse

import numpy as np
import pinocchio as pin

import wbid
from wbid.loading import MODELS, robots_dir
from wbid.sim import MujocoSim
from wbid.walk_controller import joint_damping

OMEGA = 10.0                  # rad/s, the error dynamics' natural frequency
KP, KD = OMEGA ** 2, 2 * OMEGA  # critical damping: e(t) = e0 (1 + ω t) e^(−ω t) from rest
ARM = 7                       # the Panda's arm joints; the last two are the fingers
# The joint trajectory q_ref(t) = q0 + A (1 − cos(2π t / T)): it starts at rest, at q0.
AMPLITUDE = np.array([0.3, -0.25, 0.3, 0.3, -0.3, 0.3, 0.3, 0.0, 0.0])   # rad (m: fingers)
PERIOD = np.array([2.0, 2.4, 1.6, 2.0, 1.2, 1.4, 1.0, 1.0, 1.0])          # s
E0 = 0.1 * np.array([1, -1, 1, -1, 1, -1, 1, 0, 0])   # rad: where the arm starts, off q_ref(0)
SAMPLES = (0.1, 0.2, 0.3, 0.5)                        # s: times at which the error is printed


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def reference(q0, t):
    """q_ref, q̇_ref, q̈_ref at time t."""
    w = 2 * np.pi / PERIOD
    return (q0 + AMPLITUDE * (1 - np.cos(w * t)), AMPLITUDE * w * np.sin(w * t),
            AMPLITUDE * w * w * np.cos(w * t))


def controller(robot, formulation=wbid.FormulationType.Reduced, regularization=0.0):
    """wbid with one task, a posture task on every joint: min ‖q̈ − q̈_des‖² (weight 1)."""
    settings = wbid.ControllerSettings()
    settings.formulation = formulation
    settings.torque_limits = False       # no constraint but the dynamics (limits: chapter 3)
    # wbid adds ε ‖q̈‖² (ε = 1e-6 by default) so that tasks leaving directions free still give a
    # definite QP; the posture task covers all of q̈ here, and ε = 0 makes the QP the lecture's.
    settings.acceleration_regularization = regularization
    ctrl = wbid.Controller(robot, settings)
    posture = wbid.PostureTask(robot, weight=1.0, kp=KP, kd=KD)
    ctrl.add_task(posture)
    return ctrl, posture


def one_tick(robot, model, q0):
    """The same answer four ways at one state, off the trajectory and moving."""
    t = 0.7
    q_ref, v_ref, a_ref = reference(q0, t)
    q = q_ref + 0.5 * E0                         # 50 mrad off the reference ...
    v = v_ref + np.array([0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.6, 0.0, 0.0])   # ... and moving
    qdd_des = a_ref + KP * (q_ref - q) + KD * (v_ref - v)
    show("tick_q", q)
    show("tick_v", v)
    show("tick_q_ref", q_ref)
    show("tick_v_ref", v_ref)
    show("tick_a_ref", a_ref)
    show("kp", KP)
    show("kd", KD)

    # 1. The QP by hand: y = (q̈, τ), cost ½ yᵀ H y + gᵀ y = ½ ‖q̈ − q̈_des‖² + const, equality
    #    [M  −I] y = −h. Its KKT system [[H, Aᵀ], [A, 0]] (y, λ) = (−g, b) is regular although H
    #    is singular in τ: the equality fixes τ.
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T             # crba fills the upper triangle
    h = pin.nonLinearEffects(model, data, q, v)
    n = model.nv
    H = np.zeros((2 * n, 2 * n))
    H[:n, :n] = np.eye(n)
    g = np.concatenate([-qdd_des, np.zeros(n)])
    A = np.hstack([M, -np.eye(n)])
    kkt = np.block([[H, A.T], [A, np.zeros((n, n))]])
    y = np.linalg.solve(kkt, np.concatenate([-g, -h]))
    tau_kkt = y[n:2 * n]                         # y = (q̈, τ, λ)

    # 2. wbid, both formulations: reduced (y = q̈, τ recovered after: on a fixed base there are
    #    no floating-base rows, so no equality at all) and full (y = (q̈, τ), the dynamics as
    #    n equalities, as in the lecture).
    answers = {}
    for name, formulation in (("reduced", wbid.FormulationType.Reduced), ("full", wbid.FormulationType.Full)):
        ctrl, posture = controller(robot, formulation)
        posture.set_reference(q_ref, v_ref, a_ref)
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        answers[name] = sol
        qp = ctrl.qp
        show(f"qp_{name}_size", [qp.H.shape[0], qp.A.shape[0], qp.C.shape[0]],
             "variables, equalities, inequalities")

    # 3. The closed form: τ = M q̈_des + h is inverse dynamics, Pinocchio's RNEA.
    tau_rnea = pin.rnea(model, data, q, v, qdd_des)

    tau = answers["reduced"].tau
    show("tau_wbid", tau, "N m, reduced formulation")
    show("qdd_wbid", answers["reduced"].qdd)
    show("tau_wbid_full", answers["full"].tau)
    show("tau_rnea", tau_rnea)
    show("tau_kkt", tau_kkt)
    show("diff_wbid_rnea", np.abs(tau - tau_rnea).max(), "N m, max over the joints")
    show("diff_full_rnea", np.abs(answers["full"].tau - tau_rnea).max())
    show("diff_kkt_rnea", np.abs(tau_kkt - tau_rnea).max())
    show("diff_qdd_wbid_des", np.abs(answers["reduced"].qdd - qdd_des).max(), "rad/s², the task is met")

    # With the default ε = 1e-6 the weighted problem min ‖q̈ − q̈_des‖² + ε ‖q̈‖² answers
    # q̈ = q̈_des / (1 + ε): a relative shift of 1e-6, nothing a robot would notice.
    eps = wbid.ControllerSettings().acceleration_regularization
    ctrl, posture = controller(robot, regularization=eps)
    posture.set_reference(q_ref, v_ref, a_ref)
    show("default_regularization", eps)
    show("qdd_wbid_default_reg", ctrl.step(q, v).qdd)


def track(robot, q0, seconds):
    """The joint trajectory in MuJoCo, from rest 0.1 rad off it (E0)."""
    sim = MujocoSim("panda")
    ctrl, posture = controller(robot)
    # MuJoCo applies the URDF's joint damping, which Pinocchio's model leaves out: compensate it.
    damping = joint_damping(sim.urdf_text, robot.actuated_joint_names)
    sim.reset(q0 + E0)
    dt = sim.timestep
    steps = int(round(seconds / dt))
    log = {k: [] for k in ("t", "q", "q_ref", "tau")}
    for k in range(steps + 1):
        t = k * dt
        q_ref, v_ref, a_ref = reference(q0, t)
        q, v = sim.state()
        posture.set_reference(q_ref, v_ref, a_ref)
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        for key, value in (("t", t), ("q", q), ("q_ref", q_ref), ("tau", sol.tau)):
            log[key].append(value)
        sim.step(np.asarray(sol.tau) + damping * v)
    log = {k: np.array(v) for k, v in log.items()}
    err = log["q"] - log["q_ref"]
    show("timestep", dt, "s, MuJoCo's step = the control period")
    show("q0", q0, "rad, q_ref(t) = q0 + A (1 − cos(2π t / T))")
    show("amplitude", AMPLITUDE, "A, rad")
    show("period", PERIOD, "T, s")
    show("e0", err[0], "rad, q(0) − q_ref(0); the arm starts at rest")
    for s in SAMPLES:
        k = int(round(s / dt))
        show(f"error_t{s:g}", err[k], f"rad, q − q_ref at t = {s:g} s, from MuJoCo")
    late = log["t"] >= 0.8
    show("error_late_max", np.abs(err[late]).max(), "rad, max |q − q_ref| over t ≥ 0.8 s")
    # What is left is the integrator's: MuJoCo's semi-implicit Euler (q̇ first, then q) moves q
    # by dt² q̈ per step where the reference moves by dt² q̈_ref / 2, a lag of about
    # (Kd / Kp) (dt / 2) |q̈_ref|, proportional to dt.
    show("lag_estimate", KD / KP * dt / 2 * np.abs(AMPLITUDE * (2 * np.pi / PERIOD) ** 2).max(),
         "rad, (Kd / Kp) (dt / 2) max |q̈_ref|")
    show("tau_ratio_max", np.abs(log["tau"] / robot.effort_limit).max(), "max |τ| / effort limit")
    return log


def plot(log, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, err = log["t"], log["q"] - log["q_ref"]
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.2))
    for j, c in zip((0, 3, 6), ("C0", "C1", "C2")):
        ax[0].plot(t, log["q_ref"][:, j], "--", color=c, lw=1)
        ax[0].plot(t, log["q"][:, j], color=c, lw=1.5, label=f"joint {j + 1}")
    ax[0].set(title="q (solid) and q_ref (dashed)", xlabel="t (s)", ylabel="rad")
    ax[0].legend(fontsize=7)
    analytic = (1 + OMEGA * t) * np.exp(-OMEGA * t)
    for j in range(ARM):
        ax[1].semilogy(t, np.maximum(np.abs(err[:, j]) / abs(E0[j]), 1e-9), lw=1)
    ax[1].semilogy(t, analytic, "k--", lw=1.5, label="(1 + ωt) e^(−ωt)")
    ax[1].set(title="|q − q_ref| / |e0|, 7 joints", xlabel="t (s)", ylim=(1e-6, 2))
    ax[1].legend(fontsize=7)
    for j in range(ARM):
        ax[2].plot(t, log["tau"][:, j], lw=1, label=f"{j + 1}")
    ax[2].set(title="τ (N m)", xlabel="t (s)")
    ax[2].legend(fontsize=6, ncol=4)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="track for 1 s instead of 3 (CI)")
    parser.add_argument("--plot", metavar="PATH", help="write the figure there (PNG)")
    args = parser.parse_args()

    robot = wbid.load_robot("panda")       # a fixed base: q = v = the 9 joints, τ too
    # Pinocchio's own model of the same URDF, for the closed forms.
    model = pin.buildModelFromUrdf(str(robots_dir() / MODELS["panda"][0]))
    q0 = robot.reference_configuration("default")
    q0[ARM:] = 0.02                        # fingers half open, away from their limits
    one_tick(robot, model, q0)
    log = track(robot, q0, 1.0 if args.quick else 3.0)
    if args.plot:
        plot(log, args.plot)


if __name__ == "__main__":
    main()
