"""Chapter 7, the reduced problem: the same answer from the 6 Newton–Euler (base) rows.

The whole-body QP can be posed over y = (q̈, τ, f) with all nv rows of the dynamics
M q̈ + h = Sᵀτ + J_cᵀf as equalities ("full"), or over y = (q̈, f) with only the 6 rows of the
floating base, M_b q̈ + h_b = J_cbᵀ f, which do not contain τ ("reduced"): τ is read off the
other rows afterwards, τ = M_j q̈ + h_j − J_cjᵀ f. wbid goes one step further on legged robots
("eliminated", ControllerSettings.eliminate_contacts): the base and contact equalities are solved
leg by leg before the QP, which is then posed in the free variables only, with no equality left.

This script runs HyQ (4 point feet) and Talos (2 soles) through a CoM sway. At every tick the
same state (q, v) goes to four controllers that differ only in the formulation — full, reduced,
eliminated, and wbid's default (eliminated, limits screened) — and their τ, q̈, f are compared;
the motion integrates the full formulation's q̈ (semi-implicit Euler, 1 kHz, rigid contacts: no
simulator). It prints the QP sizes each one builds (controller.qp) and the median step time
(solution.timings.total, the C++ step: update + build + solve), with the machine's load.

    .venv/bin/python examples/tutorial/07_reduced.py [--quick] [--plot PATH]

Prints "name = value" lines; tests/python/test_tutorial_reduced_lab.py checks the sizes against
the lecture's counts and the final answers of every formulation against Pinocchio's RNEA.
"""

import argparse
import os

import numpy as np

from wbid import problems

DT = 1e-3  # s, the control period
# name -> the ControllerSettings fields that make it. Limits are not screened in the first three,
# so that controller.qp always holds every row the lecture counts (torque limits included).
VARIANTS = {
    "full": dict(formulation="full", screen_constraints=False),
    "reduced": dict(formulation="reduced", eliminate_contacts=False, screen_constraints=False),
    "eliminated": dict(formulation="reduced", eliminate_contacts=True, screen_constraints=False),
    "default": dict(formulation="reduced"),  # eliminated, and limits screened: what wbid.Controller does
}
# robot -> (set-up of wbid.problems, sway amplitude (m) and direction, period (s))
ROBOTS = {
    "hyq": (problems.hyq_standing, 0.03, np.array([0.0, 1.0, 0.0]), 1.0),    # sideways, 3 cm
    "talos": (problems.talos_standing, 0.04, np.array([0.0, 1.0, 0.0]), 2.0),  # over the left sole
}


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def build(robot_name):
    """The four controllers of one robot, all with the same tasks, contacts and references."""
    make = ROBOTS[robot_name][0]
    out = {}
    for name, fields in VARIANTS.items():
        fields = dict(fields)
        robot, ctrl, q0, com = make(fields.pop("formulation"), **fields)
        out[name] = (ctrl, com)
    return robot, q0, out


def newton_euler_check(robot, ctrl, sol):
    """The lecture's two steps on wbid's own matrices at the last state: the 6 base rows hold
    without τ, and the other rows give τ back. Returns (max |base residual|, max |τ − τ_rows|)."""
    M, h = ctrl.state.M, ctrl.state.h
    Jf = np.vstack([ctrl.contact(name).force_jacobian for name in ctrl.contact_names])
    r = M @ sol.qdd + h - Jf.T @ sol.f   # = Sᵀτ: zero on the base rows
    return float(np.abs(r[:6]).max()), float(np.abs(r[6:] - sol.tau).max())


def run(robot_name, steps):
    robot, q, controllers = build(robot_name)
    _, amplitude, direction, period = ROBOTS[robot_name]
    v = np.zeros(robot.nv)
    start = controllers["full"][0].state.com
    w = 2 * np.pi / period
    times = {name: [] for name in VARIANTS}
    diff = {name: np.zeros((steps, 3)) for name in VARIANTS}   # per tick: |Δτ|, |Δq̈|, |Δf| (inf-norms)
    scale = np.zeros((steps, 3))                                # per tick: 1 + |τ|, 1 + |q̈|, 1 + |f| (full)
    for k in range(steps):
        t = k * DT                                  # y = A (1 - cos ωt) / 2: starts at rest
        y, dy, ddy = amplitude / 2 * np.array([1 - np.cos(w * t), w * np.sin(w * t), w**2 * np.cos(w * t)])
        sols = {}
        for name, (ctrl, com) in controllers.items():
            com.set_reference(start + y * direction, dy * direction, ddy * direction)
            sol = ctrl.step(q, v)
            if not sol.ok:
                raise SystemExit(f"{robot_name} {name}: the QP failed: {sol.message}")
            sols[name] = sol
            times[name].append(sol.timings.total)
        ref = sols["full"]
        scale[k] = [1 + np.abs(ref.tau).max(), 1 + np.abs(ref.qdd).max(), 1 + np.abs(ref.f).max()]
        for name, sol in sols.items():
            diff[name][k] = [np.abs(sol.tau - ref.tau).max(), np.abs(sol.qdd - ref.qdd).max(),
                             np.abs(sol.f - ref.f).max()]
        v = v + DT * ref.qdd                        # semi-implicit Euler: v first, then q
        q = robot.integrate(q, DT * v)

    warm = min(50, steps // 4)                      # the first steps build the workspaces
    show(f"{robot_name}_nv", robot.nv)
    show(f"{robot_name}_na", robot.na)
    full = controllers["full"][0]
    show(f"{robot_name}_contacts", [full.contact(c).force_dim for c in full.contact_names],
         "force variables per contact")
    show(f"{robot_name}_com_shift", full.state.com - start, "m, at the end")
    show(f"{robot_name}_q", q)
    show(f"{robot_name}_v", v)
    summary = {}
    for name, (ctrl, _) in controllers.items():
        qp = ctrl.qp
        sizes = [qp.g.size, qp.b.size, qp.l.size]
        sol = ctrl.step(q, v)                       # the answer at the final state, for the test
        base, recovery = newton_euler_check(robot, ctrl, sol)
        med = float(np.median(times[name][warm:]))
        show(f"{robot_name}_{name}_qp", sizes, "variables, equalities, inequalities")
        show(f"{robot_name}_{name}_step_us", med, f"median over {steps - warm} steps")
        show(f"{robot_name}_{name}_step_p90_us", float(np.percentile(times[name][warm:], 90)))
        show(f"{robot_name}_{name}_diff_max", diff[name].max(axis=0), "|Δτ| N m, |Δq̈|, |Δf| N vs full, over the run")
        show(f"{robot_name}_{name}_diff_rel", (diff[name] / scale).max(axis=0), "the same over 1 + |τ|, 1 + |q̈|, 1 + |f|")
        show(f"{robot_name}_{name}_newton_euler", [base, recovery], "base rows residual, τ recovery")
        show(f"{robot_name}_{name}_qdd", sol.qdd)
        show(f"{robot_name}_{name}_tau", sol.tau)
        for cname, wrench in ctrl.contact_forces().items():
            show(f"{robot_name}_{name}_force_{cname}", wrench, "N (N m): world axes, at the frame")
        summary[name] = dict(sizes=sizes, median=med, diff=diff[name] / scale)
    return summary


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    names = list(VARIANTS)
    width = 0.38
    for i, (robot_name, summary) in enumerate(results.items()):
        x = np.arange(len(names)) + (i - 0.5) * width
        med = [summary[n]["median"] for n in names]
        bars = ax[0].bar(x, med, width, label=robot_name)
        for b, n in zip(bars, names):
            s = summary[n]["sizes"]
            ax[0].text(b.get_x() + b.get_width() / 2, b.get_height() * 1.08, f"{s[0]}/{s[1]}/{s[2]}",
                       ha="center", fontsize=7, rotation=90)
    ax[0].set_xticks(np.arange(len(names)), names)
    ax[0].set_yscale("log")
    ax[0].set_ylim(top=ax[0].get_ylim()[1] * 6)
    ax[0].set(ylabel="median step time (µs)", title="step time; QP variables/equalities/inequalities")
    ax[0].legend(fontsize=8, loc="upper right")
    for robot_name, summary in results.items():
        for n, style in (("reduced", "-"), ("eliminated", "--"), ("default", ":")):
            d = summary[n]["diff"][:, 0]
            block = 20                              # the largest over each 20 ms
            d = d[: len(d) // block * block].reshape(-1, block).max(axis=1)
            ax[1].semilogy(np.arange(len(d)) * block * DT, np.maximum(d, 1e-16), style, lw=1,
                           drawstyle="steps-post", label=f"{robot_name}, {n}")
    ax[1].set(xlabel="t (s)", ylabel="|τ − τ_full|∞ / (1 + |τ_full|∞), max per 20 ms",
              title="the same torques as the full QP")
    ax[1].legend(fontsize=7, ncol=2)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="300 ticks per robot instead of 2000 (CI)")
    parser.add_argument("--plot", help="write the figure there (PNG)")
    args = parser.parse_args()
    steps = 300 if args.quick else 2000
    results = {name: run(name, steps) for name in ROBOTS}
    show("load", os.getloadavg(), "1, 5, 15 min load averages of the machine")
    show("cpus", os.cpu_count())
    if args.plot:
        plot(results, args.plot)
        print(f"written {args.plot}")


if __name__ == "__main__":
    main()
