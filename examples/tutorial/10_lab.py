"""Chapter 10, the lab: quasi-static control vs the whole-body QP vs the QP with friction cones.

HyQ stands on MuJoCo's floor and sways its centre of mass sideways, first slowly, then fast.
Three controllers run at the course's 4 ms control period (250 Hz; MuJoCo steps at 1 kHz and
holds the torques in between) with the same references and the same PD gains:

* **quasi-static**: a desired wrench on the robot at its CoM, w = [m (c̈_ref − g); I_G ω̇_ref],
  mapped to the four ground forces by least squares, f = G⁺ w (G: the grasp matrix of the feet
  about the CoM; the pseudo-inverse gives the smallest f that makes w), then
  τ = g_j(q) − J_cjᵀ f: the legs' gravity compensated, each leg pushing its f into the ground.
  No model of the motion (q̈ = 0), no friction or unilaterality: f_n < 0 asks a foot to pull.
* **QP**: wbid's whole-body QP (CoM, trunk orientation and posture tasks, the full dynamics,
  rigid point contacts), with friction unlimited (μ = 100). wbid's pyramids keep f_n ≥ 0 at any
  μ, so this one already refuses to pull.
* **QP + cones**: the same with the floor's friction in the contacts (μ = the floor's, inner
  pyramid: the cone's inscribed 4-facet pyramid).

All three add D q̇ for the URDF joint damping MuJoCo applies (0.1 N m s/rad). Everything scored
is measured on the simulator: its CoM against the reference, its trunk attitude, its contact
forces (a foot's friction ratio |f_t|/f_n, its lift-offs), how far the feet slide, the torques.

    .venv/bin/python examples/tutorial/10_lab.py [--quick] [--plot PATH] [--control-period 0.001]

Prints "name = value" lines; tests/python/test_tutorial_reduced_lab.py checks them against
Pinocchio (the CoM of the final simulated state, the quasi-static mapping) and the simulator's
forces.
"""

import argparse
import os

import mujoco
import numpy as np

import wbid
from wbid.joint_friction import urdf_joint_dynamics
from wbid.robots import load_config
from wbid.sim import MujocoSim
from wbid.sim.conversions import base_rpy
from wbid.sim.disturbances import set_floor_friction
from wbid.stand import settled_configuration

SIM_DT, CONTROL_DT = 1e-3, 4e-3             # s: MuJoCo's step, the controller's period (250 Hz)
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
KP, KD = 100.0, 20.0                         # CoM and trunk gains (1/s², 1/s): ω = 10 rad/s, critical
GRAVITY = np.array([0.0, 0.0, -9.81])


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def attitude_error(R_ref, R):
    """Small-angle rotation vector (world) taking R to R_ref."""
    E = R_ref @ R.T
    return 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])


class QuasiStatic:
    """The wrench at the CoM, distributed by a pseudo-inverse; τ = g_j(q) − J_cjᵀ f."""

    name = "quasi-static"

    def __init__(self, robot, damping):
        self.robot, self.damping = robot, damping
        self.state = wbid.RobotState(robot)          # at (q, v): CoM, Jacobians, inertia
        self.static = wbid.RobotState(robot)         # at (q, 0): h = g(q)
        self.feet = [robot.frame_id(f) for f in FEET]
        self.trunk = robot.frame_id("trunk")

    def start(self, q, v):
        self.state.update(q, v)
        self.R_ref = self.state.frame_rotation(self.trunk)
        return self.state.com

    def command(self, q, v, c_ref, dc_ref, ddc_ref):
        st = self.state
        st.update(q, v)
        self.static.update(q, np.zeros_like(v))
        m = self.robot.mass
        c, dc = st.com, st.com_velocity
        force = m * (ddc_ref + KP * (c_ref - c) + KD * (dc_ref - dc) - GRAVITY)
        R = st.frame_rotation(self.trunk)
        omega = st.frame_velocity(self.trunk)[3:]
        # The robot's composite inertia about its CoM, world axes (the angular rows of the
        # centroidal map on the base's angular velocity, which is in the base's own axes).
        inertia = st.centroidal_map[3:, 3:6] @ R.T
        moment = inertia @ (KP * attitude_error(self.R_ref, R) - KD * omega)
        wrench = np.concatenate([force, moment])
        p = [st.frame_position(i) for i in self.feet]
        G = np.vstack([np.hstack([np.eye(3)] * 4), np.hstack([skew(pi - c) for pi in p])])  # 6 x 12
        f = np.linalg.pinv(G) @ wrench               # least squares: the smallest f with G f = w
        Jc = np.vstack([st.frame_jacobian(i)[:3] for i in self.feet])   # 12 x nv, world axes
        tau = self.static.h[6:] - Jc[:, 6:].T @ f + self.damping * v[6:]
        self.last = dict(q=q, v=v, wrench=wrench, f=f, tau=tau)
        return tau, f.reshape(4, 3)


class WholeBodyQP:
    """wbid's QP: CoM, trunk orientation and posture tasks, point contacts with friction mu."""

    def __init__(self, robot, damping, mu, name):
        self.robot, self.damping, self.name = robot, damping, name
        self.ctrl = wbid.Controller(robot)           # reduced formulation, torque limits
        self.com = wbid.CoMTask(kp=KP, kd=KD)
        self.trunk = wbid.FrameTask(robot, "trunk", type=wbid.FrameTaskType.Orientation, kp=KP, kd=KD)
        self.posture = wbid.PostureTask(robot, weight=1e-4, kp=10.0, kd=6.3)
        for task in (self.com, self.trunk, self.posture):
            self.ctrl.add_task(task)
        for foot in FEET:
            self.ctrl.add_contact(wbid.PointContact(robot, foot, mu=mu))

    def start(self, q, v):
        self.ctrl.update(q, v)
        self.posture.set_reference_from_configuration(q)
        self.trunk.set_reference(np.zeros(3), self.ctrl.state.frame_rotation(self.robot.frame_id("trunk")))
        return self.ctrl.state.com

    def command(self, q, v, c_ref, dc_ref, ddc_ref):
        self.com.set_reference(c_ref, dc_ref, ddc_ref)
        sol = self.ctrl.step(q, v)
        if not sol.has_command:
            raise RuntimeError(f"{self.name}: no command ({sol.message})")
        forces = self.ctrl.contact_forces()
        f = np.array([forces[foot] for foot in FEET])
        return sol.tau + self.damping * v[6:], f


# The sway: one sideways CoM motion y = A (1 − cos ωt) / 2 per phase, over whole periods (each
# starts and ends at rest at the start), faster and faster. Peak acceleration A ω² / 2 =
# 0.30, 1.18, 2.66, 4.74 m/s². At 2 Hz the motion asks for more than the floor can give: a
# lateral force of 0.48 m g (μ = 0.5, and 0.35 along y in the controller's inner pyramid), and a
# ZMP at y = 0.34 m, beyond the left feet (y = 0.32 m).
AMPLITUDE = 0.06                                 # m, peak to peak, to the left (+y)
FREQUENCIES = (0.5, 1.0, 1.5, 2.0)               # Hz
FLOOR_MU = 0.5                                   # MuJoCo's floor (HyQ's config has 0.8)


def sway(t, phases):
    """(y, ẏ, ÿ) of the CoM offset at t; phases: [(duration, frequency)]."""
    for duration, frequency in phases:
        if t < duration:
            w = 2 * np.pi * frequency
            return AMPLITUDE / 2 * np.array([1 - np.cos(w * t), w * np.sin(w * t), w**2 * np.cos(w * t)])
        t -= duration
    return np.zeros(3)


def run(controller, sim, q0, phases, control_dt=CONTROL_DT):
    """One controller on the simulator from the settled state q0, the torques held over each
    control period; logs every simulator tick, stops at a fall."""
    sim.reset(q0)
    q, v = sim.state()
    start = controller.start(q, v)
    left = np.array([0.0, 1.0, 0.0])
    period = int(round(control_dt / SIM_DT))
    n = int(round(sum(p[0] for p in phases) / SIM_DT))
    feet0 = sim.foot_positions()
    L = {k: [] for k in ("t", "com", "com_ref", "com_vel", "rpy", "f_sim", "f_cmd", "slide", "tau", "tau_cmd_max")}
    fell_t = None
    for k in range(n):
        t = k * SIM_DT
        y = sway(t, phases)
        c_ref = start + y[0] * left
        q, v = sim.state()
        if k % period == 0:                          # the controller's tick
            tau, f_cmd = controller.command(q, v, c_ref, y[1] * left, y[2] * left)
        sim.step(tau)                                # MuJoCo clamps τ to the 150 N m limits
        # mj_step computed its forces and kinematics at the state it started from, (q, v) at t,
        # and left them in sim.data: the contact forces, the CoM, the feet are those of time t.
        contacts = sim.foot_contacts()
        feet = sim.foot_positions()
        L["t"].append(t)
        L["com"].append(np.array(sim.data.subtree_com[sim.base_body]))
        L["com_ref"].append(c_ref)
        L["com_vel"].append(com_velocity(sim))
        L["rpy"].append(base_rpy(q))
        L["f_sim"].append([contacts[f][1] for f in FEET])
        L["f_cmd"].append(f_cmd)
        L["slide"].append([np.linalg.norm((feet[f] - feet0[f])[:2]) for f in FEET])
        L["tau"].append(np.clip(tau, -controller.robot.effort_limit, controller.robot.effort_limit))
        L["tau_cmd_max"].append(np.max(np.abs(tau) / controller.robot.effort_limit))
        if sim.base_height() < 0.5 * q0[2] or sim.non_foot_ground_contact() or abs(base_rpy(q)[0]) > 0.5:
            fell_t = t
            break
    mujoco.mj_forward(sim.model, sim.data)           # the state the last step reached
    L["com_vel"].append(com_velocity(sim))
    L = {k: np.asarray(x, float) for k, x in L.items()}
    L["fell_t"] = fell_t
    L["final_q"] = sim.state()[0]
    L["final_com"] = np.array(sim.data.subtree_com[sim.base_body])
    return L


def com_velocity(sim):
    """MuJoCo's CoM velocity (world) at the state of its last forward pass."""
    mujoco.mj_subtreeVel(sim.model, sim.data)
    return sim.data.subtree_linvel[sim.base_body].copy()


def phase_metrics(L, phases):
    """Per phase reached: what the simulator did (CoM error, roll, its contact forces: friction
    ratio, lift-offs, mean total force; the feet's slide) and what the controller asked (its
    forces' friction ratio and smallest normal force, its torques)."""
    out = []
    ends = np.cumsum([p[0] for p in phases])
    which = np.searchsorted(ends, L["t"], side="right")  # the phase of each tick, as sway() has it
    for i, (duration, frequency) in enumerate(phases):
        k = which == i
        if not k.any():
            break
        e = np.linalg.norm(L["com"][k] - L["com_ref"][k], axis=1)
        fs, fc = L["f_sim"][k], L["f_cmd"][k]
        loaded = fs[:, :, 2] > 1.0                       # N: a foot is carrying something
        ratio_sim = np.hypot(fs[..., 0], fs[..., 1]) / np.where(loaded, fs[..., 2], np.inf)
        pushing = fc[:, :, 2] > 1.0
        ratio_cmd = np.hypot(fc[..., 0], fc[..., 1]) / np.where(pushing, fc[..., 2], np.inf)
        # The first slip: a loaded foot at the floor's μ (MuJoCo's friction saturates: sliding).
        sliding = np.nonzero((ratio_sim >= FLOOR_MU - 1e-3).any(axis=1))[0]
        idx = np.nonzero(k)[0]
        out.append(dict(
            hz=frequency, complete=L["fell_t"] is None or L["fell_t"] >= ends[i],
            com_err_rms=float(np.sqrt(np.mean(e**2))), com_err_max=float(e.max()),
            roll_ptp=float(np.degrees(np.ptp(L["rpy"][k, 0]))),
            ratio_sim_max=float(ratio_sim.max()), unloaded_ticks=int((~loaded).sum()),
            fn_sim_min=float(fs[:, :, 2].min()), force_sim_mean=fs.sum(axis=1).mean(axis=0),
            com_vel_change=L["com_vel"][idx[-1] + 1] - L["com_vel"][idx[0]],   # over the phase's steps
            slip_t=float(L["t"][idx[sliding[0]]]) if len(sliding) else -1.0,
            ratio_cmd_at_slip=float(ratio_cmd[sliding[0]].max()) if len(sliding) else 0.0,
            ratio_cmd_max=float(ratio_cmd.max()), fn_cmd_min=float(fc[:, :, 2].min()),
            slide_max=float(L["slide"][k].max()),
            tau_max=float(np.abs(L["tau"][k]).max()), tau_cmd_ratio_max=float(L["tau_cmd_max"][k].max()),
        ))
    return out


def plot(logs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    colors = {"qs": "C3", "qp": "C0", "cones": "C2"}
    for key, L in logs.items():
        c = colors[key]
        t = L["t"]
        ax[0, 0].plot(t, np.degrees(L["rpy"][:, 0]), c, lw=1, label=L["name"])
        err = np.linalg.norm(L["com"] - L["com_ref"], axis=1)
        ax[0, 1].semilogy(t, 1e3 * np.maximum(err, 1e-6), c, lw=1, label=L["name"])
        fs = L["f_sim"]
        loaded = fs[:, :, 2] > 1.0
        ratio = np.where(loaded, np.hypot(fs[..., 0], fs[..., 1]) / np.where(loaded, fs[..., 2], 1.0), 0.0)
        ax[1, 0].plot(t, ratio.max(axis=1), c, lw=1, label=L["name"])
        ax[1, 1].plot(t, L["f_cmd"][:, :, 2].min(axis=1), c, lw=1, label=L["name"])
    ax[1, 0].axhline(FLOOR_MU, color="k", lw=0.8, ls="--")
    ax[1, 0].text(0.05, FLOOR_MU + 0.02, "floor μ: sliding", fontsize=8)
    ax[1, 1].axhline(0.0, color="k", lw=0.8, ls="--")
    ax[0, 0].set(ylabel="trunk roll (°, MuJoCo)", title="sway ±3 cm at 0.5, 1, 1.5, 2 Hz: the trunk's roll",
                 ylim=(-1.5, 1.5))
    ax[0, 1].set(ylabel="|CoM − reference| (mm)", title="tracking error (MuJoCo's CoM)")
    ax[1, 0].set(xlabel="t (s)", ylabel="max |f_t| / f_n over the feet", title="friction used (MuJoCo's forces)")
    ax[1, 1].set(xlabel="t (s)", ylabel="min commanded f_n (N)", title="normal force asked for (< 0: pull)")
    ax[1, 0].set_ylim(0, 0.6)
    ax[1, 1].set_ylim(-400, 400)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        for t in np.cumsum([p[0] for p in logs["cones"]["phases"]])[:-1]:
            a.axvline(t, color="0.6", lw=0.6)
    ax[0, 0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one period per sway instead of two (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    parser.add_argument("--control-period", type=float, default=CONTROL_DT,
                        help="s, a multiple of MuJoCo's 1 ms step (default: the course's 4 ms)")
    args = parser.parse_args()
    if not 1 <= round(args.control_period / SIM_DT) <= 100:
        parser.error("--control-period must be 1 to 100 ms")
    periods = 1 if args.quick else 2
    phases = [(periods / hz, hz) for hz in FREQUENCIES]

    config = load_config("hyq")
    sim = MujocoSim(config, timestep=SIM_DT)
    set_floor_friction(sim.model, FLOOR_MU)
    q0 = settled_configuration(sim, config)          # the feet pressed into the floor by their sinking
    robot = wbid.RobotModel.from_urdf_string(sim.urdf_text, wbid.BaseType.FreeFlyer)   # the sim's URDF
    damping = urdf_joint_dynamics(sim.urdf_text, robot.actuated_joint_names, "damping")
    controllers = {
        "qs": QuasiStatic(robot, damping),
        "qp": WholeBodyQP(robot, damping, 100.0, "QP"),               # friction unlimited
        "cones": WholeBodyQP(robot, damping, FLOOR_MU, "QP + cones"),  # the floor's μ
    }
    show("mass", robot.mass, "kg")
    show("floor_mu", FLOOR_MU)
    show("control_period", args.control_period, "s")
    show("frequencies", FREQUENCIES, "Hz, one phase each")
    show("phase_durations", [p[0] for p in phases], "s")
    logs = {}
    for key, controller in controllers.items():
        L = run(controller, sim, q0, phases, args.control_period)
        L["name"], L["phases"] = controller.name, phases
        logs[key] = L
        show(f"{key}_fell", L["fell_t"] is not None)
        if L["fell_t"] is not None:
            show(f"{key}_fell_t", L["fell_t"], "s: the base rolled over 0.5 rad or hit the floor")
        for m in phase_metrics(L, phases):
            p = f"{key}_{m.pop('hz'):g}hz"
            for name, value in m.items():
                show(f"{p}_{name}", value)
        show(f"{key}_final_q", L["final_q"], "the simulator's state at the end")
        show(f"{key}_final_com", L["final_com"], "m, MuJoCo's CoM there")
    qs = controllers["qs"].last                       # the quasi-static mapping at its last tick
    for name in ("q", "v", "wrench", "f", "tau"):
        show(f"qs_check_{name}", np.ravel(qs[name]))
    show("load", os.getloadavg(), "1, 5, 15 min load averages")
    if args.plot:
        plot(logs, args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
