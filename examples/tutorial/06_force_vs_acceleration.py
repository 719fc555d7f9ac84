"""Chapter 6, force tasks and acceleration tasks: the CoM task both ways.

A task can ask for an acceleration, ‖A q̈ − a_ref‖², or for a force, ‖A_f f − f_ref‖². The CoM
gives the two side by side:

- acceleration level (wbid.CoMTask):   J_com q̈ + J̇_com q̇ = c̈_ref
- force level (wbid.CoMForceTask):     Σ f = m (c̈_ref − g)            (Newton's law)

with the same PD reference c̈_ref = c̈_des + Kp (c_des − c) + Kd (ċ_des − ċ). The QP's base rows
(chapter 4) hold Newton's law for every candidate (q̈, f), Σf = m (c̈ − g), so the force task's
error is m times the acceleration task's: with weights w_force = w_acc / m² the two tasks are
the same problem. The script shows, on HyQ:

1. one state, the three answers: CoMTask (w = 1), CoMForceTask (w = 1/m²), CoMForceTask (w = 1);
2. a CoM sway integrated on the model (semi-implicit Euler, 1 kHz, rigid feet) with the first
   two: the same motion;
3. the same sway against a stiff posture task (weight 0.1), which holds the CoM back: here the
   force task with w = 1 is m² ≈ 7500 times heavier than the acceleration task with w = 1;
4. in MuJoCo, a 15 kg payload the controller's model does not know: both tasks let HyQ sag by
   the same Δm g / (m Kp); a force task told the true mass (a Python task, 10 lines: the
   force level needs m only, not the model's M and h) holds the height.

    .venv/bin/python examples/tutorial/06_force_vs_acceleration.py [--quick] [--plot PATH]

Prints "name = value" lines; tests/python/test_tutorial_contacts.py checks them with Pinocchio
(dynamics, CoM, Newton's law) and the MuJoCo simulator's contact forces.
"""

import argparse

import numpy as np

import wbid

DT = 1e-3                                       # s, the control period
FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
KP, KD = 100.0, 20.0                            # the CoM's gains: critically damped, ω = 10 rad/s
SWAY, PERIOD = np.array([0.0, 0.05, 0.02]), 1.0  # m (sideways, up), s
PAYLOAD = 15.0                                  # kg, on the simulated trunk only


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


class CoMForceWithMass(wbid.Task):
    """Σf = mass (c̈_ref − g) with a mass of our own, not the model's (HyQ's point contacts:
    three force components each, world axes, so Σf is a row of identity blocks)."""

    def __init__(self, mass, gravity, weight):
        super().__init__("com_force_mass", 3, weight)
        self.mass, self.gravity = mass, np.asarray(gravity)
        self.c_des = None

    def compute(self, state, contacts, rows):
        if self.c_des is None:                     # hold the CoM where it first is
            self.c_des = state.com
        acc_ref = KP * (self.c_des - state.com) - KD * state.com_velocity
        rows.resize(3, 0, 0, contacts.nf)          # a row block on f only
        rows.A_f = np.tile(np.eye(3), (1, contacts.nf // 3))
        rows.set_target(self.mass * (acc_ref - self.gravity))


def make_controller(robot, q, com, posture_weight=1e-3):
    """The CoM task given, trunk orientation, posture, four point feet (μ = 0.7)."""
    controller = wbid.Controller(robot)          # reduced formulation, torque limits on
    trunk = wbid.FrameTask(robot, "trunk", type=wbid.FrameTaskType.Orientation, weight=0.5,
                           kp=100.0, kd=20.0)
    posture = wbid.PostureTask(robot, weight=posture_weight, kp=10.0, kd=6.0)
    for task in (com, trunk, posture):
        controller.add_task(task)
    for foot in FEET:
        controller.add_contact(wbid.PointContact(robot, foot, mu=0.7))
    posture.set_reference_from_configuration(q)
    controller.update(q, np.zeros(robot.nv))
    trunk.set_reference(np.zeros(3), controller.state.frame_rotation(robot.frame_id("trunk")))
    return controller


def com_task(kind, weight):
    cls = wbid.CoMTask if kind == "acc" else wbid.CoMForceTask
    return cls(weight=weight, kp=KP, kd=KD)


def same_state(robot, m):
    """Three CoM tasks at HyQ's standing state, the CoM asked 2 cm left and 1 cm up."""
    q = robot.reference_configuration("standing")
    answers = {}
    for name, kind, weight in (("acc", "acc", 1.0), ("force", "force", 1.0 / m**2),
                               ("force_w1", "force", 1.0)):
        com = com_task(kind, weight)
        controller = make_controller(robot, q, com)
        c0 = controller.state.com
        com.set_reference(c0 + np.array([0.0, 0.02, 0.01]))
        solution = controller.step(q, np.zeros(robot.nv))
        forces = controller.contact_forces()
        answers[name] = (solution, forces, KP * np.array([0.0, 0.02, 0.01]))  # c̈_ref at rest
    return q, answers


def sway(robot, kind, weight, seconds, posture_weight=1e-3):
    """Integrates the controller's q̈ through a sway c_ref = c0 + SWAY (1 − cos ωt) / 2."""
    q = robot.reference_configuration("standing")
    com = com_task(kind, weight)
    controller = make_controller(robot, q, com, posture_weight)
    q0, v = q.copy(), np.zeros(robot.nv)
    start = controller.state.com
    w = 2 * np.pi / PERIOD
    log = {"t": [], "com": [], "error": [], "posture": []}
    for k in range(int(round(seconds / DT))):
        t = k * DT
        com.set_reference(start + SWAY * (1 - np.cos(w * t)) / 2, SWAY * w * np.sin(w * t) / 2,
                          SWAY * w**2 * np.cos(w * t) / 2)
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed at t = {t:.3f} s: {solution.message}")
        log["t"].append(t)
        log["com"].append(controller.state.com)
        log["error"].append(np.linalg.norm(com.error))
        log["posture"].append(np.abs(q[7:] - q0[7:]).max())
        v = v + DT * solution.qdd
        q = robot.integrate(q, DT * v)
    controller.update(q, v)
    return q, controller.state.com, {k: np.array(x) for k, x in log.items()}


def payload_in_mujoco(kind, seconds, t_load):
    """HyQ in MuJoCo holds its CoM; at t_load a payload lands on the simulated trunk.
    Returns the log: time, CoM height above the feet (model CoM, from the simulator's state),
    the simulator's Σf_z, and the controller's."""
    from wbid.sim import MujocoSim
    from wbid.sim.disturbances import Payload

    sim = MujocoSim("hyq")                        # the same cleaned URDF as the controller's
    robot = wbid.RobotModel.from_urdf_string(sim.urdf_text, wbid.BaseType.FreeFlyer)
    m = robot.mass
    if kind == "acc":
        com = wbid.CoMTask(weight=1.0, kp=KP, kd=KD)
    elif kind == "force":
        com = wbid.CoMForceTask(weight=1.0 / m**2, kp=KP, kd=KD)
    else:                                         # told the mass: m, then m + the payload
        com = CoMForceWithMass(m, robot.gravity, weight=1.0 / m**2)
    q, v = sim.state()
    controller = make_controller(robot, q, com)
    log = {k: [] for k in ("t", "height", "fz_sim", "fz_ctrl")}
    loaded = False
    for k in range(int(round(seconds / DT))):
        t = k * DT
        if t >= t_load and not loaded:
            Payload(PAYLOAD).setup(sim)           # the plant's trunk gets heavier, not the model
            loaded = True
            if kind == "mass":
                com.mass = m + PAYLOAD
        q, v = sim.state()
        solution = controller.step(q, v)
        if not solution.ok:
            raise SystemExit(f"the QP failed at t = {t:.3f} s: {solution.message}")
        feet = sim.foot_positions()
        log["t"].append(t)
        log["height"].append(controller.state.com[2] - np.mean([feet[f][2] for f in FEET]))
        log["fz_sim"].append(sum(c[1][2] for c in sim.foot_contacts().values()))
        log["fz_ctrl"].append(sum(f[2] for f in controller.contact_forces().values()))
        sim.step(solution.tau + 0.1 * v[6:])      # + the URDF joint damping MuJoCo applies
    return m, sim.total_mass, {k: np.array(x) for k, x in log.items()}


def plot(sways, conflict, mujoco_runs, sag_closed, t_load, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    for kind, style, label in (("acc", "-", "CoMTask, w = 1"), ("force", "--", "CoMForceTask, w = 1/m²")):
        log = sways[kind]
        c = log["com"] - log["com"][0]
        ax[0].plot(log["t"], 100 * c[:, 1], style, color="C0", lw=2 if kind == "acc" else 1.2,
                   label=f"{label}: y")
        ax[0].plot(log["t"], 100 * c[:, 2], style, color="C1", lw=2 if kind == "acc" else 1.2,
                   label=f"{label}: z")
    diff = np.abs(sways["acc"]["com"] - sways["force"]["com"]).max()
    ax[0].set(xlabel="t (s)", ylabel="CoM displacement (cm)",
              title=f"Consistent weights: max |Δc| = {diff:.1e} m")
    ax[0].legend(fontsize=7)
    for name, style, label in (("acc", "-", "CoMTask, w = 1"), ("force_w1", "-", "CoMForceTask, w = 1"),
                               ("acc_m2", ":", "CoMTask, w = m²")):
        log = conflict[name]
        ax[1].semilogy(log["t"], 1000 * np.maximum(log["error"], 1e-7), style, lw=1.5, label=label,
                       color={"acc": "C0", "force_w1": "C3", "acc_m2": "k"}[name])
    ax[1].set(xlabel="t (s)", ylabel="|c_ref − c| (mm)", title="The same sway against a posture task (w = 0.1)")
    ax[1].legend(fontsize=7)
    for kind, style, label in (("acc", "-", "CoMTask"), ("force", "--", "CoMForceTask (model's m)"),
                               ("mass", "-", "force task told m + 15 kg")):
        log = mujoco_runs[kind]
        i = np.searchsorted(log["t"], t_load) - 1
        shown = log["t"] >= t_load - 0.3            # after the landing at the start
        ax[2].plot(log["t"][shown], 1000 * (log["height"] - log["height"][i])[shown], style,
                   lw=2 if kind != "force" else 1.2,
                   label=label, color={"acc": "C0", "force": "C1", "mass": "C2"}[kind])
    ax[2].axhline(-1000 * sag_closed, color="k", lw=0.8, ls=":")
    ax[2].text(t_load - 0.3, -1000 * sag_closed + 0.6, "−Δm g / (m Kp)", fontsize=7)
    ax[2].set(xlabel="t (s)", ylabel="CoM height above the feet (mm)",
              title=f"MuJoCo: {PAYLOAD:.0f} kg lands on the trunk at {t_load} s")
    ax[2].legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(path, dpi=85)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    args = parser.parse_args()
    seconds, mj_seconds, t_load = (0.6, 1.2, 0.3) if args.quick else (1.5, 2.0, 0.5)
    robot = wbid.load_robot("hyq")
    m = robot.mass
    show("mass", m, "kg, the model's")

    # 1. One state, three answers.
    q, answers = same_state(robot, m)
    show("state_q", q)
    for name in ("acc", "force", "force_w1"):
        solution, forces, acc_ref = answers[name]
        show(f"{name}_qdd", solution.qdd)
        show(f"{name}_tau", solution.tau)
        show(f"{name}_f", np.concatenate([forces[f] for f in FEET]), "N, the 4 feet stacked")
    show("acc_ref", answers["acc"][2], "m/s², c̈_ref = Kp (c_des − c) at rest")
    for name in ("force", "force_w1"):
        show(f"{name}_minus_acc_tau_max", np.abs(answers[name][0].tau - answers["acc"][0].tau).max(), "N m")

    # 2. The same sway with consistent weights: the same motion.
    sways = {}
    for kind, weight in (("acc", 1.0), ("force", 1.0 / m**2)):
        q_end, c_end, sways[kind] = sway(robot, kind, weight, seconds)
        show(f"sway_{kind}_q", q_end)
        show(f"sway_{kind}_com", c_end, "m, at the end")
        show(f"sway_{kind}_error_max", sways[kind]["error"].max(), "m")
    show("sway_com_difference_max", np.abs(sways["acc"]["com"] - sways["force"]["com"]).max(), "m")

    # 3. Against a stiff posture task the weights' units show: w = 1 on a force task is the
    # acceleration task's w = m².
    conflict = {}
    for name, kind, weight in (("acc", "acc", 1.0), ("force_w1", "force", 1.0), ("acc_m2", "acc", m**2)):
        _, _, conflict[name] = sway(robot, kind, weight, seconds, posture_weight=0.1)
        show(f"conflict_{name}_error_max", conflict[name]["error"].max(), "m, |c_ref − c|")
        show(f"conflict_{name}_posture_max", conflict[name]["posture"].max(), "rad, the joints' largest move")

    # 4. MuJoCo: a payload the model does not know.
    runs = {}
    for kind in ("acc", "force", "mass"):
        m_model, m_plant, runs[kind] = payload_in_mujoco(kind, mj_seconds, t_load)
        log = runs[kind]
        i = np.searchsorted(log["t"], t_load) - 1
        show(f"payload_{kind}_sag", log["height"][i] - log["height"][-1],
             "m, the CoM's drop relative to the feet, at the end")
        show(f"payload_{kind}_fz_sim", log["fz_sim"][-1], "N, MuJoCo's Σf_z at the end")
        show(f"payload_{kind}_fz_ctrl", log["fz_ctrl"][-1], "N, the controller's")
    show("payload", PAYLOAD, "kg")
    show("plant_mass", m_plant, "kg, MuJoCo's robot with it")
    sag = PAYLOAD * 9.81 / (m * KP)
    show("sag_closed_form", sag, "m, Δm g / (m Kp): the PD's answer to a weight it does not expect")
    show("payload_time", mj_seconds, "s, simulated per run")
    if args.plot:
        plot(sways, conflict, runs, sag, t_load, args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
