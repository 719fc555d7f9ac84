"""Tutorial 2: task-space inverse dynamics on the Panda arm: a hand task, a posture in its null space.

The hand's pose (6 rows) is a task on q̈ through its Jacobian, ẍ = J q̈ + J̇ q̇, with the PD
reference ẍ_ref = ẍ_des + Kp e + Kd ė; a posture task q̈_p = Kp' (q0 − q) − Kd' q̇ takes the 3
directions the hand leaves free (7 arm joints and 2 fingers: 9 − 6). With weights (hand 1,
posture r) the QP is the least-squares problem

    min ‖J q̈ + J̇ q̇ − ẍ_ref‖² + r ‖q̈ − q̈_p‖²,  τ = M q̈ + h,

whose closed form is q̈ = (JᵀJ + r I)⁻¹ (Jᵀ b + r q̈_p), b = ẍ_ref − J̇ q̇. As r → 0 it tends to
the strict hierarchy q̈ = J⁺ b + (I − J⁺J) q̈_p, which wbid solves exactly with priorities. The
operational-space controller τ = Jᵀ Λ b + h + N̄ᵀ M q̈_p (Λ = (J M⁻¹ Jᵀ)⁻¹) is the same hierarchy
with the posture measured in the kinetic-energy metric ‖q̈ − q̈_p‖²_M: a four-line custom task.

The script computes each of them at one state, then reaches for a target with the model's own
dynamics (semi-implicit Euler at 1 kHz, no simulator) under weights and priorities.

    .venv/bin/python examples/tutorial/02_task_space.py [--quick] [--plot PATH]

Prints "name = value" lines (tests/python/test_tutorial_arm.py checks them with Pinocchio).
"""

import argparse

import numpy as np
import pinocchio as pin

import wbid
from wbid.gait import quintic_profile
from wbid.loading import MODELS, robots_dir

HAND = "panda_hand_tcp"
KP, KD = 100.0, 20.0                      # hand: ω = 10 rad/s, critically damped
KP_POSTURE, KD_POSTURE = 10.0, 2 * np.sqrt(10.0)
RATIOS = 10.0 ** np.arange(0, -9, -1)     # posture weight / hand weight
REACH = np.array([0.15, 0.25, -0.15])     # m, world: the reach of part 2
REACH_TIME = 0.5                          # s, a quintic from the start to the target
VARIANTS = (1e-1, 1e-2, 1e-4, "priority")


def show(name, value, comment=""):
    """One "name = value" line; arrays as (nested) lists of floats at full precision."""
    value = np.asarray(value, dtype=float).tolist()
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


class KineticPosture(wbid.Task):
    """‖q̈ − q̈_p‖²_M = ‖Lᵀ (q̈ − q̈_p)‖² with M = L Lᵀ: the posture in the kinetic-energy metric."""

    def __init__(self, robot, q_ref, weight=1.0):
        super().__init__("kinetic_posture", robot.nv, weight)
        self.q_ref = np.array(q_ref)

    def compute(self, state, contacts, rows):
        L = np.linalg.cholesky(state.M)
        qdd_p = KP_POSTURE * (self.q_ref - state.q) - KD_POSTURE * state.v
        rows.resize(state.robot.nv, state.robot.nv, 0, 0)
        rows.A_qdd = L.T
        rows.set_target(L.T @ qdd_p)


def controller(robot, q_ref, ratio, kinetic=False):
    """The hand task (weight 1) and a posture task: weight `ratio`, or priority 1 ("priority")."""
    settings = wbid.ControllerSettings()
    settings.torque_limits = False          # the unconstrained problems (limits: chapter 3)
    settings.acceleration_regularization = 0.0   # the posture covers every joint: definite
    ctrl = wbid.Controller(robot, settings)
    hand = wbid.FrameTask(robot, HAND, type=wbid.FrameTaskType.Pose, kp=KP, kd=KD)
    strict = ratio == "priority"
    weight = 1.0 if strict else ratio
    if kinetic:
        posture = KineticPosture(robot, q_ref, weight)
    else:
        posture = wbid.PostureTask(robot, weight=weight, kp=KP_POSTURE, kd=KD_POSTURE)
        posture.set_reference(q_ref)
    ctrl.add_task(hand, priority=0)
    ctrl.add_task(posture, priority=1 if strict else 0)   # one level: weights; two: strict
    return ctrl, hand


def one_tick(robot, model, q0):
    data = model.createData()
    fid = model.getFrameId(HAND)
    q = q0 + np.array([0.2, 0.15, -0.1, 0.3, 0.1, -0.2, 0.3, 0.0, 0.0])
    v = np.array([0.4, -0.3, 0.2, 0.5, -0.4, 0.3, 0.6, 0.0, 0.0])
    pin.framesForwardKinematics(model, data, q)
    here = data.oMf[fid]
    p_des = here.translation + np.array([0.05, -0.03, 0.04])
    R_des = pin.rpy.rpyToMatrix(0.1, 0.2, -0.1) @ here.rotation
    v_des = np.array([0.1, 0.0, -0.1, 0.0, 0.2, 0.0])   # [linear; angular], world axes
    a_des = np.array([0.5, -0.5, 0.0, 0.3, 0.0, 0.0])
    for name, value in (("tick_q", q), ("tick_v", v), ("posture_q_ref", q0), ("p_des", p_des),
                        ("R_des", R_des), ("v_des", v_des), ("a_des", a_des), ("kp", KP), ("kd", KD),
                        ("kp_posture", KP_POSTURE), ("kd_posture", KD_POSTURE)):
        show(name, value)

    def solve(ratio, kinetic=False):
        ctrl, hand = controller(robot, q0, ratio, kinetic)
        hand.set_reference(p_des, R_des, v_des, a_des)
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        return sol

    # The closed forms from Pinocchio: J and J̇ q̇ (the hand's classical acceleration at q̈ = 0) in
    # world axes, the PD reference, M and h.
    pin.computeJointJacobians(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    velocity = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    error = np.concatenate([p_des - here.translation, pin.log3(R_des @ here.rotation.T)])
    b = a_des + KP * error + KD * (v_des - velocity) - drift     # J q̈ = b: the hand's wish
    qdd_p = KP_POSTURE * (q0 - q) - KD_POSTURE * v
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    n = model.nv

    # Weights: the damped least squares.
    r = 1e-3
    qdd = np.linalg.solve(J.T @ J + r * np.eye(n), J.T @ b + r * qdd_p)
    tau_ls = M @ qdd + h
    tau = solve(r).tau
    show("weighted_ratio", r)
    show("tau_weighted", tau, "N m, wbid, posture weight 1e-3")
    show("tau_weighted_closed_form", tau_ls)
    show("diff_weighted", np.abs(tau - tau_ls).max(), "N m")

    # Priorities: the hand exactly, the posture as close as it can get in the hand's null space.
    Jp = np.linalg.pinv(J)
    qdd_s = Jp @ b + (np.eye(n) - Jp @ J) @ qdd_p
    tau_s = M @ qdd_s + h
    tau_prio = solve("priority").tau
    show("tau_priority", tau_prio, "N m, wbid, hand at priority 0, posture 1")
    show("tau_priority_closed_form", tau_s)
    show("diff_priority", np.abs(tau_prio - tau_s).max(), "N m")

    # Operational space: τ = Jᵀ Λ b + h + N̄ᵀ M q̈_p, N̄ᵀ = I − Jᵀ J̄ᵀ, J̄ = M⁻¹ Jᵀ Λ.
    Minv = np.linalg.inv(M)
    Lam = np.linalg.inv(J @ Minv @ J.T)
    Jbar = Minv @ J.T @ Lam
    tau_osc = J.T @ Lam @ b + h + (np.eye(n) - J.T @ Jbar.T) @ M @ qdd_p
    tau_kin = solve("priority", kinetic=True).tau
    show("tau_osc", tau_osc, "N m, operational-space closed form")
    show("tau_kinetic_priority", tau_kin, "N m, wbid, hand ≻ posture in the M metric")
    show("diff_osc", np.abs(tau_kin - tau_osc).max(), "N m")
    # The two hierarchies differ only in the null space: same hand acceleration.
    show("osc_vs_priority_tau", np.abs(tau_osc - tau_prio).max(), "N m")
    show("osc_vs_priority_hand_acc", np.abs(J @ Minv @ (tau_osc - tau_prio)).max(), "m/s², rad/s²")

    # The weight ratio: from compromise to strict.
    taus = np.array([solve(r).tau for r in RATIOS])
    qdds = np.linalg.solve(M, (taus - h).T).T
    residual = np.linalg.norm(qdds @ J.T - b, axis=1)
    show("sweep_ratio", RATIOS)
    show("sweep_tau", taus, "N m, one row per ratio")
    show("sweep_hand_residual", residual, "‖J q̈ − b‖, m/s² and rad/s²")
    show("sweep_tau_to_priority", np.abs(taus - tau_s).max(axis=1), "N m, max |τ − τ_priority|")
    return RATIOS, residual, np.abs(taus - tau_s).max(axis=1)


def reach(robot, q0, variant, seconds, dt=1e-3):
    """The hand along a quintic to start + REACH, its rotation held, the posture held at q0."""
    ctrl, hand = controller(robot, q0, variant)
    q, v = q0.copy(), np.zeros(robot.nv)
    ctrl.update(q, v)
    fid = robot.frame_id(HAND)
    start, R0 = ctrl.state.frame_position(fid), ctrl.state.frame_rotation(fid)
    times, errors = [], []
    for k in range(int(round(seconds / dt))):
        s, ds, dds = quintic_profile(k * dt / REACH_TIME)   # 10 s³ − 15 s⁴ + 6 s⁵, s ∈ [0, 1]
        p_ref = start + REACH * s
        hand.set_reference(p_ref, R0, np.concatenate([REACH * ds / REACH_TIME, np.zeros(3)]),
                           np.concatenate([REACH * dds / REACH_TIME**2, np.zeros(3)]))
        sol = ctrl.step(q, v)
        assert sol.ok, sol.message
        times.append(k * dt)
        errors.append(np.linalg.norm(ctrl.state.frame_position(fid) - p_ref))
        v = v + dt * sol.qdd                 # semi-implicit Euler on the model's dynamics
        q = q + dt * v
    ctrl.update(q, v)
    final = np.linalg.norm(ctrl.state.frame_position(fid) - (start + REACH))
    return np.array(times), np.array(errors), q, final


def plot(sweep, runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ratios, residual, to_strict = sweep
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.4))
    ax[0].loglog(ratios, residual, "o-", label="hand residual ‖J q̈ − b‖")
    ax[0].loglog(ratios, to_strict, "s-", label="max |τ − τ_priority| (N m)")
    ax[0].set(title="one tick: weights → priorities", xlabel="posture weight / hand weight")
    ax[0].legend(fontsize=8)
    for variant, (t, err) in runs.items():
        label = "priorities" if variant == "priority" else f"weight ratio {variant:g}"
        ax[1].semilogy(t, np.maximum(err, 1e-12), label=label)
    ax[1].axvline(REACH_TIME, color="grey", lw=0.8, ls=":")
    ax[1].set(title="reach: |hand − reference| (m)", xlabel="t (s)", ylim=(1e-12, 1))
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s of reach instead of 2 (CI)")
    parser.add_argument("--plot", metavar="PATH", help="write the figure there (PNG)")
    args = parser.parse_args()

    robot = wbid.load_robot("panda")
    model = pin.buildModelFromUrdf(str(robots_dir() / MODELS["panda"][0]))   # the same URDF
    q0 = robot.reference_configuration("default")
    q0[7:] = 0.02                           # fingers half open
    sweep = one_tick(robot, model, q0)

    seconds = 1.0 if args.quick else 2.0
    show("reach_offset", REACH, "m, world")
    runs = {}
    for variant in VARIANTS:
        t, err, q, final = reach(robot, q0, variant, seconds)
        runs[variant] = (t, err)
        tag = "priority" if variant == "priority" else f"{variant:g}"
        show(f"reach_{tag}_q_final", q)
        show(f"reach_{tag}_error_max", err.max(), "m, |hand − reference| over the run")
        show(f"reach_{tag}_error_final", final, "m, |hand − target| at the end")
    if args.plot:
        plot(sweep, runs, args.plot)


if __name__ == "__main__":
    main()
