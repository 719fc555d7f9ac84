"""Step time vs degrees of freedom and vs number of contacts (figures, not a test).

    python benchmarks/scaling.py [--steps 3000] [--plot benchmarks/scaling.png]

Robots: UR5 (6 DoF, fixed base, end-effector task), HyQ (18, 4 point contacts), G1 (35, 2 soles),
Talos (38, 2 soles); each with CoM (or frame) + posture tasks and torque limits, both
formulations, the active-set backends ("auto": DAQP, eiquadprog as a second opinion). Then HyQ
with 1-4 feet in contact. Prints a markdown table
(medians of the C++ step time over `--steps` steps, in µs) and writes a plot.
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

import wbid

FEET = ["lf_foot", "lh_foot", "rf_foot", "rh_foot"]
SOLES = {"g1": ["left_ankle_roll_link", "right_ankle_roll_link"],
         "talos": ["left_sole_link", "right_sole_link"]}


def setup(name, formulation, solver, n_contacts=None):
    robot = wbid.load_robot(name)
    s = wbid.ControllerSettings()
    s.formulation = wbid.FormulationType.Full if formulation == "full" else wbid.FormulationType.Reduced
    s.solver = solver
    ctrl = wbid.Controller(robot, s)
    names = robot.reference_configuration_names()
    q = robot.reference_configuration(names[0]) if names else robot.neutral_configuration()
    posture = wbid.PostureTask(robot, weight=1e-2, kp=10.0, kd=6.0)
    posture.set_reference_from_configuration(q)
    ctrl.add_task(posture)
    if robot.floating_base:
        task = wbid.CoMTask(kp=100.0, kd=20.0)
        if name in SOLES:
            for sole in SOLES[name][:n_contacts]:
                ctrl.add_contact(wbid.SurfaceContact(robot, sole, 0.2, 0.08))
        else:
            for foot in FEET[:n_contacts]:
                ctrl.add_contact(wbid.PointContact(robot, foot))
    else:
        task = wbid.FrameTask(robot, "tool0", kp=100.0, kd=20.0)
    ctrl.add_task(task)
    ctrl.update(q, np.zeros(robot.nv))
    if isinstance(task, wbid.CoMTask):
        target = lambda k: task.set_reference(ctrl.state.com + [0, 0.01 * np.sin(1e-3 * k), 0])
    else:
        p0 = ctrl.state.frame_position(task.frame_id)
        R0 = ctrl.state.frame_rotation(task.frame_id)
        target = lambda k: task.set_reference(p0 + [0, 0.01 * np.sin(1e-3 * k), 0], R0)
    return robot, ctrl, q, target


def median_step(name, formulation, solver, steps, n_contacts=None):
    robot, ctrl, q, target = setup(name, formulation, solver, n_contacts)
    v = np.zeros(robot.nv)
    times = []
    for k in range(steps + 100):
        target(k)
        sol = ctrl.step(q, v)
        if k >= 100:
            times.append(sol.timings.total)
    qp = ctrl.qp
    return float(np.median(times)), (int(qp.g.size), int(qp.b.size), int(qp.l.size)), sol.ok


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--plot", default=os.path.join(os.path.dirname(__file__), "scaling.png"))
    args = p.parse_args()
    solvers = [s for s in ("auto", "daqp", "eiquadprog") if s in wbid.available_solvers()]
    robots = [("ur5", None), ("hyq", 4), ("g1", 2), ("talos", 2)]
    rows = []
    print("| robot | nv | QP n/eq/in (reduced) | " + " | ".join(f"{f} {s}" for f in ("reduced", "full") for s in solvers) + " |")
    print("|---|---|---|" + "---|" * (2 * len(solvers)))
    for name, nc in robots:
        cells, dims, nv = [], None, wbid.load_robot(name).nv
        for formulation in ("reduced", "full"):
            for solver in solvers:
                t, d, ok = median_step(name, formulation, solver, args.steps, nc)
                dims = dims or d
                cells.append(t)
                rows.append(dict(robot=name, nv=nv, formulation=formulation, solver=solver, us=t, qp=d, ok=ok))
        print(f"| {name} | {nv} | {dims[0]}/{dims[1]}/{dims[2]} | " + " | ".join(f"{c:.1f}" for c in cells) + " |")
    print()
    print("| HyQ feet in contact | QP n/eq/in (reduced) | " + " | ".join(f"{f} {s}" for f in ("reduced", "full") for s in solvers) + " |")
    print("|---|---|" + "---|" * (2 * len(solvers)))
    for nc in (1, 2, 3, 4):
        cells, dims = [], None
        for formulation in ("reduced", "full"):
            for solver in solvers:
                t, d, ok = median_step("hyq", formulation, solver, args.steps, nc)
                dims = dims or d
                cells.append(t)
                rows.append(dict(robot="hyq", contacts=nc, formulation=formulation, solver=solver, us=t, qp=d, ok=ok))
        print(f"| {nc} | {dims[0]}/{dims[1]}/{dims[2]} | " + " | ".join(f"{c:.1f}" for c in cells) + " |")
    with open(os.path.splitext(args.plot)[0] + ".json", "w") as f:
        json.dump({"load": os.getloadavg(), "rows": rows}, f, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for formulation in ("reduced", "full"):
        for solver in solvers:
            pts = [(r["nv"], r["us"]) for r in rows if "contacts" not in r and r["formulation"] == formulation and r["solver"] == solver]
            ax[0].plot(*zip(*pts), "o-", label=f"{formulation}, {solver}")
            pts = [(r["contacts"], r["us"]) for r in rows if "contacts" in r and r["formulation"] == formulation and r["solver"] == solver]
            ax[1].plot(*zip(*pts), "o-", label=f"{formulation}, {solver}")
    ax[0].set(xlabel="nv (UR5, HyQ, G1, Talos)", ylabel="step time median (µs)", title="vs degrees of freedom")
    ax[1].set(xlabel="HyQ feet in contact", ylabel="step time median (µs)", title="vs contacts")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=90)
    print(f"written {args.plot} (load {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
