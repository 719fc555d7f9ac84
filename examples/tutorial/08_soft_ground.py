"""Chapter 8, compliant contacts: HyQ on soft MuJoCo ground, rigid vs compliant contact models.

The floor is a spring and a damper under each foot, K = 10 kN/m, D = 200 N s/m (MuJoCo's soft
contact, designed so: the script prints the stiffness MuJoCo actually applies). HyQ stands on it
(≈ 21 mm deep) and bobs its CoM up and down, ±2 cm at 3 Hz (7.1 m/s² peak): every foot's load
swings by ±0.7 m g / 4, which on this floor needs the feet to travel ±15 mm. Three controllers,
the same tasks and gains, 1 kHz (wbid.soft.SoftWalkController, the experiment of
docs/soft_terrain.md in short):

* **rigid**: PointContact, J q̈ + J̇ q̇ = 0: the feet do not move, the forces are free variables;
* **one tick**: CompliantContact with the lecture's model, f_n = K ε + D ε̇ at the next tick, the
  penetration ε propagated from the QP's own foot accelerations (ε̈ = −n·(J q̈ + J̇ q̇)); its QP
  can change a foot's force by only K dt² + D dt = 0.21 N per m/s² of foot acceleration, so the
  CoM task is replaced by a trunk-position task (same gains);
* **horizon**: the same law imposed 20 ms ahead (wbid's default), K T² + D T = 8 N per m/s²,
  with the CoM task.

Everything scored is measured on the simulator: MuJoCo's CoM against the reference, its normal
forces against the QP's, its foot penetrations against the controller's propagated ones.

    .venv/bin/python examples/tutorial/08_soft_ground.py [--quick] [--plot PATH]

--quick: the vertical sway only, 2 s (metrics over the last 1 s: 3 periods); without it also
the sideways sway ±2 cm at 3 Hz, which the rigid model does not survive, 4 s each (metrics
after 1 s, as in docs/soft_terrain.md). Prints "name = value" lines, checked by
tests/python/test_tutorial_reduced_lab.py against closed forms (the static sinking m g / (4 K),
Newton's law on the simulator's forces) and Pinocchio (the CoM of the final simulated state).
"""

import argparse
import os

import mujoco
import numpy as np

from wbid.soft import ContactModel
from wbid.soft.experiments import Disturbance, Terrain, make_sim, run_stand

K, D = 1e4, 200.0                  # N/m, N s/m per foot: the floor, and the compliant models' law
HORIZON = 0.02                     # s, the preview horizon of wbid's compliant contact
# name -> (contact model, position task): "trunk" replaces the CoM task (the one-tick law)
CONTROLLERS = {
    "rigid": (ContactModel("rigid"), "com"),
    "one_tick": (ContactModel("compliant", K, D, horizon=None), "trunk"),
    "horizon": (ContactModel("compliant", K, D, horizon=HORIZON), "com"),
}
DISTURBANCES = {
    "sway_z": Disturbance("sway", 0.02, (0.0, 0.0, 1.0), 3.0),   # up and down, ±2 cm at 3 Hz
    "sway_y": Disturbance("sway", 0.02, (0.0, 1.0, 0.0), 3.0),   # sideways, ±2 cm at 3 Hz
}
FEET_SHOWN = "lf_foot"
METRICS = ("com_err_rms", "com_err_max", "force_err_rms", "pen_max", "pen_model_err_rms", "slip_max",
           "base_z_ptp", "roll_ptp", "tau_max", "qp_failures", "fell")


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def plot(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    colors = {"rigid": "C3", "one_tick": "C1", "horizon": "C2"}
    for name, run in runs.items():
        L, c = run.logs, colors[name]
        t = L["t"]
        j = list(run.feet).index(FEET_SHOWN)
        e = np.linalg.norm(L["com"] - L["com_ref"], axis=1)
        ax[0].semilogy(t, 1e3 * np.maximum(e, 1e-6), c, lw=1, label=name.replace("_", " "))
        ax[1].plot(t, L["force_qp"][:, j] - L["force"][:, j], c, lw=1)
        if np.isfinite(L["pen_model"][:, j]).any():
            ax[2].plot(t, 1e3 * (L["pen_model"][:, j] - L["pen"][:, j]), c, lw=1)
    ax[0].set(ylabel="|CoM − ref| (mm)", title="HyQ on K = 10 kN/m, CoM ±2 cm at 3 Hz (vertical): MuJoCo's CoM",
              ylim=(1e-2, 10))
    ax[1].set(ylabel="f_QP − f_MuJoCo (N)", title=f"{FEET_SHOWN}: the QP's normal force minus MuJoCo's", ylim=(-12, 12))
    ax[2].set(xlabel="t (s)", ylabel="ε_model − ε_MuJoCo (mm)",
              title=f"{FEET_SHOWN}: the compliant models' propagated penetration minus MuJoCo's")
    ax[0].legend(fontsize=8, ncol=3)
    for a in ax:
        a.grid(True, alpha=0.3)
        a.axvline(runs["rigid"].transient, color="k", lw=0.5, ls=":")
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the vertical sway only, 2 s (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    args = parser.parse_args()
    duration, transient = (2.0, 1.0) if args.quick else (4.0, 1.0)
    disturbances = ["sway_z"] if args.quick else list(DISTURBANCES)

    terrain = Terrain.soft(K, D)
    shown = {}
    for dname in disturbances:
        for cname, (model, task) in CONTROLLERS.items():
            sim = make_sim("hyq", terrain)       # 1 kHz, the soft floor under every foot
            run = run_stand(model, terrain, DISTURBANCES[dname], duration=duration, transient=transient,
                            position_task=task, sim=sim, stop_on_fall=False)
            L, m = run.logs, run.metrics
            if not shown:                        # the floor and the robot, once
                mass = sim.total_mass
                show("K", K, "N/m per foot, the floor as designed")
                show("D", D, "N s/m")
                show("mass", mass, "kg, MuJoCo's")
                for foot, (k_eq, b_eq) in sorted(L["truth"].items()):
                    show(f"K_eq_{foot}", [k_eq, b_eq], "N/m, N s/m: what MuJoCo applies (efc rows)")
                show("pen_start", L["pen"][0], f"m, after 0.5 s at rest: {', '.join(run.feet)}")
                show("pen_start_mean", L["pen"][0].mean(), f"m; m g / (4 K) = {mass * 9.81 / 4 / K:.6f}")
            p = f"{dname}_{cname}"
            for key in METRICS:
                if np.isfinite(m[key]):          # the rigid model has no penetration of its own
                    show(f"{p}_{key}", m[key])
            window = L["t"] >= transient
            show(f"{p}_force_sim_mean", L["force"][window].sum(axis=1).mean(),
                 f"N, Σ MuJoCo normal forces, mean over t ≥ {transient:g} s")
            show(f"{p}_window", [transient, L["t"][-1] + sim.timestep], "s")
            if dname == "sway_z":
                mujoco.mj_forward(sim.model, sim.data)   # the kinematics of the state reached
                q, _ = sim.state()
                show(f"{p}_final_q", q, "MuJoCo's state at the end")
                show(f"{p}_final_com", sim.data.subtree_com[sim.base_body], "m, MuJoCo's CoM there")
                shown[cname] = run
    show("load", os.getloadavg(), "1, 5, 15 min load averages")
    if args.plot:
        plot(shown, args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
