"""Tutorial 3: feasibility constraints in MuJoCo: the Panda's shoulder driven into its joint limit.

The lecture's limits are linear inequalities of the same QP:

    torque        τ_min <= τ <= τ_max                        (τ = M q̈ + h: rows on q̈)
    acceleration  q̈_min <= q̈ <= q̈_max
    velocity      (q̇_min − q̇) / dT <= q̈ <= (q̇_max − q̇) / dT       q̇ after dT, constant q̈
    position      2 (q_min − q − dT q̇) / dT² <= q̈ <= 2 (q_max − q − dT q̇) / dT²

Joint 1 (the vertical axis) is asked to go 0.7 rad past its upper limit (posture reference
3.6 rad, kp = 100) from 0; the other joints hold their posture. MuJoCo's own joint limits are
switched off, so nothing but the controller keeps the joint in its range. Three runs:

    A  torque limits only: the torque saturates, the joint runs through its limit;
    B  + velocity and position limits over dT = 50 ms: the velocity limit caps the cruise, the
       position bound brakes, and the joint passes the limit by ≈ 0.067 v dT (below);
    C  + an acceleration limit, and the position bounds moved in by that 0.067 v_max dT: it
       stops at the limit without crossing it.

and B again for several horizons dT: the overshoot against the prediction, the braking torque.

    .venv/bin/python examples/tutorial/03_limits.py [--quick] [--plot PATH]

Prints "name = value" lines (tests/python/test_tutorial_arm.py checks them against the URDF's
limits, read by Pinocchio, and the closed-form overshoot).
"""

import argparse

import numpy as np

import wbid
from wbid.sim import MujocoSim
from wbid.walk_controller import joint_damping

JOINT = 0                    # panda_joint1, range ±2.8973 rad, 2.175 rad/s, 87 N m
TARGET = 3.6                 # rad: the posture reference, past the upper limit
KP, KD = 100.0, 20.0
DT_LIMITS = 0.05             # s, the horizon dT of runs B and C
ACC_LIMIT = 30.0             # rad/s², run C
# The position bound, binding, makes d = q_max − q obey ½ dT² d̈ + dT ḋ + d = 0: a second-order
# law of natural frequency √2 / dT and damping ratio 1/√2. It starts binding at d = v dT, moving
# at v, so d(t) = v dT e^(−t/dT) cos(t/dT), whose minimum, at t = 3π dT / 4, is −v dT · OVERSHOOT.
OVERSHOOT = np.exp(-0.75 * np.pi) / np.sqrt(2)           # 0.0670


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = np.asarray(value, dtype=float).tolist()
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def simulate(sim, robot, q0, seconds, velocity=False, position=False, dT=DT_LIMITS,
             acc_limit=None, margin=None):
    """One run in MuJoCo; returns its log (joint 1's q, q̇, q̈ measured, τ, what bound)."""
    settings = wbid.ControllerSettings()          # torque limits on by default (URDF effort)
    settings.joint_limits = wbid.JointLimitSettings(
        acceleration=acc_limit is not None, velocity=velocity, position=position, dt=dT)
    ctrl = wbid.Controller(robot, settings)
    if acc_limit is not None:
        ctrl.joint_limits.set_acceleration_limit(np.full(robot.na, acc_limit))
    if margin is not None:
        ctrl.joint_limits.set_position_limits(robot.lower_position_limit + margin,
                                              robot.upper_position_limit - margin)
    posture = wbid.PostureTask(robot, kp=KP, kd=KD)
    q_ref = q0.copy()
    q_ref[JOINT] = TARGET
    posture.set_reference(q_ref)
    ctrl.add_task(posture)

    damping = joint_damping(sim.urdf_text, robot.actuated_joint_names)
    limit = robot.effort_limit
    sim.reset(q0)
    dt = sim.timestep
    keys = ("t", "q", "v", "tau", "tau_max_ratio", "torque", "velocity", "position", "acceleration")
    log = {k: [] for k in keys}
    first = None
    failures = 0
    for k in range(int(round(seconds / dt))):
        q, v = sim.state()
        sol = ctrl.step(q, v)
        failures += not sol.ok
        if first is None:
            first = (q, v, sol.qdd, sol.tau)
        # What binds joint 1: block "torque_limits", or "joint_limits" with the limit as source.
        bound = {"torque" if c.block == "torque_limits" else c.source
                 for c in ctrl.active_constraints() if c.row == JOINT}
        for key, value in (("t", k * dt), ("q", q[JOINT]), ("v", v[JOINT]), ("tau", sol.tau[JOINT]),
                           ("tau_max_ratio", np.abs(sol.tau / limit).max())):
            log[key].append(value)
        for source in ("torque", "velocity", "position", "acceleration"):
            log[source].append(source in bound)
        # MuJoCo's joint damping is not in the model: compensate it, within the effort limits.
        sim.step(np.clip(sol.tau + damping * v, -limit, limit))
    log = {k: np.array(v) for k, v in log.items()}
    log["qdd"] = np.diff(log["v"], append=np.nan) / dt     # MuJoCo's acceleration, (v⁺ − v) / dt
    log["first"], log["failures"] = first, failures
    return log


def report(tag, log):
    show(f"{tag}_q_max", log["q"].max(), "rad, joint 1 in MuJoCo")
    show(f"{tag}_v_max", np.abs(log["v"]).max(), "rad/s")
    show(f"{tag}_qdd_max", np.nanmax(np.abs(log["qdd"])), "rad/s², measured in MuJoCo")
    show(f"{tag}_tau_max", np.abs(log["tau"]).max(), "N m, wbid's command")
    show(f"{tag}_tau_ratio_max", log["tau_max_ratio"].max(), "max |τ| / effort over the joints")
    for source in ("torque", "velocity", "position", "acceleration"):
        show(f"{tag}_{source}_binding", log[source].mean(), "fraction of the ticks")
    show(f"{tag}_qp_failures", log["failures"])


def plot(runs, sweep, limits, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    q_max, v_max, tau_max = limits
    fig, ax = plt.subplots(2, 3, figsize=(12, 5.6))
    ax = ax.ravel()
    colors = {"A": "0.6", "B": "C0", "C": "C2"}
    names = {"A": "A torque limits", "B": "B + velocity, position", "C": "C + acceleration, margin"}
    for tag, log in runs.items():
        t, c = log["t"], colors[tag]
        ax[0].plot(t, log["q"], color=c, label=names[tag])
        if tag != "A":
            ax[1].plot(t, 1e3 * (log["q"] - q_max), color=c, label=names[tag])
        ax[2].plot(t, log["v"], color=c)
        ax[3].plot(t, log["qdd"], color=c, lw=0.8)
        ax[4].plot(t, log["tau"], color=c, lw=0.8)
    ax[0].axhline(q_max, color="k", ls="--", lw=0.8)
    ax[0].set(title="q₁ (rad); URDF limit dashed", xlabel="t (s)")
    ax[0].legend(fontsize=7)
    ax[1].axhline(0, color="k", ls="--", lw=0.8)
    ax[1].axhline(-1e3 * OVERSHOOT * v_max * DT_LIMITS, color="C2", ls=":", lw=0.8)
    ax[1].set(title="q₁ − q_max (mrad), near the limit", xlabel="t (s)", xlim=(1.2, runs["B"]["t"][-1]),
              ylim=(-30, 12))
    ax[2].axhline(v_max, color="k", ls="--", lw=0.8)
    ax[2].set(title="q̇₁ (rad/s); A peaks off the chart", xlabel="t (s)", ylim=(-1, 1.6 * v_max))
    ax[3].axhline(ACC_LIMIT, color="C2", ls=":", lw=0.8)
    ax[3].axhline(-ACC_LIMIT, color="C2", ls=":", lw=0.8)
    ax[3].set(title="q̈₁ in MuJoCo (rad/s²); C's limit dotted", xlabel="t (s)", ylim=(-60, 60))
    for s in (1, -1):
        ax[4].axhline(s * tau_max, color="k", ls="--", lw=0.8)
    ax[4].set(title="τ₁ (N m); effort limit dashed", xlabel="t (s)")
    zoom = ax[4].inset_axes([0.24, 0.5, 0.4, 0.4])       # the first 60 ms: A saturated
    for tag, log in runs.items():
        zoom.plot(1e3 * log["t"], log["tau"], color=colors[tag])
    zoom.axhline(tau_max, color="k", ls="--", lw=0.8)
    zoom.set(xlim=(0, 60), ylim=(0, 95))
    zoom.tick_params(labelsize=6)
    zoom.set_xlabel("ms", fontsize=6)
    dts, over, tau_peak = sweep
    ax[5].plot(1e3 * dts, 1e3 * over, "o-", label="measured overshoot (mrad)")
    ax[5].plot(1e3 * dts, 1e3 * OVERSHOOT * v_max * dts, "k--", label="0.067 v_max dT")
    ax[5].plot(1e3 * dts, tau_peak / 10, "s-", label="peak |τ₁| / 10 (N m)")
    ax[5].set(title="run B for several horizons", xlabel="dT (ms)")
    ax[5].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer horizons in the dT sweep (CI)")
    parser.add_argument("--plot", metavar="PATH", help="write the figure there (PNG)")
    args = parser.parse_args()

    sim = MujocoSim("panda")
    sim.model.jnt_limited[:] = 0          # no joint limit in the simulator: only the controller's
    # The controller's model from the simulator's URDF text (the same as example-robot-data's).
    robot = wbid.RobotModel.from_urdf_string(sim.urdf_text, wbid.BaseType.Fixed)
    q0, _ = sim.state()                   # the SRDF's "default" posture
    q0[7:] = 0.02                         # fingers half open, away from their limits
    q_max = robot.upper_position_limit[JOINT]
    v_max = robot.velocity_limit[JOINT]
    tau_max = robot.effort_limit[JOINT]
    margin = OVERSHOOT * robot.velocity_limit * DT_LIMITS
    seconds = 2.0
    show("joint_limits_urdf", [q_max, v_max, tau_max], "rad, rad/s, N m (joint 1)")
    show("dT", DT_LIMITS, "s")
    show("acc_limit", ACC_LIMIT, "rad/s², run C")
    show("margin", margin[JOINT], "rad, run C: 0.067 v_max dT")

    runs = {
        "A": simulate(sim, robot, q0, seconds),
        "B": simulate(sim, robot, q0, seconds, velocity=True, position=True),
        "C": simulate(sim, robot, q0, seconds, velocity=True, position=True, acc_limit=ACC_LIMIT,
                      margin=margin),
    }
    for tag, log in runs.items():
        report(tag, log)
    q, v, qdd, tau = runs["A"]["first"]   # the first tick of A, where the torque saturates
    show("A_first_q", q)
    show("A_first_v", v)
    show("A_first_qdd", qdd)
    show("A_first_tau", tau)

    # The horizon: a short dT stops closer to the limit but brakes harder, and its velocity bound
    # lets the joint start at v_max / dT (at 10 ms, 217 rad/s²: the torque limit binds); a long
    # one brakes gently and passes further.
    dts = np.array([0.01, 0.05, 0.1] if args.quick else [0.01, 0.02, 0.05, 0.1])
    over, tau_peak, torque = [], [], []
    for dT in dts:
        log = runs["B"] if dT == DT_LIMITS else simulate(sim, robot, q0, seconds, True, True, dT)
        over.append(log["q"].max() - q_max)
        tau_peak.append(np.abs(log["tau"][log["position"]]).max())
        torque.append(log["torque"].mean())
    show("sweep_dT", dts, "s")
    show("sweep_overshoot", over, "rad, max q₁ − q_max")
    show("sweep_predicted", OVERSHOOT * v_max * dts, "rad, 0.067 v_max dT")
    show("sweep_braking_tau_max", tau_peak, "N m, max |τ₁| while the position bound binds")
    show("sweep_torque_binding", torque, "fraction of the ticks τ₁ is at its limit")
    if args.plot:
        plot(runs, (dts, np.array(over), np.array(tau_peak)), (q_max, v_max, tau_max), args.plot)


if __name__ == "__main__":
    main()
