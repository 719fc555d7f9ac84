"""Chapter 9: HyQ's static walk (crawl) in MuJoCo, with weights and then with strict priorities.

The lecture's example of a whole-body controller at work: a quadruped crawls, one foot at a
time. Two tasks do the walking: the CoM follows the planner's trajectory and the swinging foot
follows its arc; the three (or four) feet on the ground are rigid contacts, hard constraints
of the QP. On HyQ's 18 DoF the count leaves no redundancy in a swing (9 stance rows, 3 CoM,
3 trunk orientation, 3 swing foot), so the tasks do not conflict and weights should do; the
second run puts them in strict priorities (CoM ≻ swing foot ≻ trunk ≻ posture) to see what
changes.

Both runs are MuJoCo simulations (wbid.walk.run_walk: the planner wbid.gait.CrawlPlanner, the
controller wbid.walk_controller.WalkController, 1 kHz). Every figure is measured on the
simulator: its CoM, its foot sites, its contact forces.

    .venv/bin/python examples/tutorial/09_crawl.py [--quick] [--distance M] [--plot PATH]
        [--logs PATH] [--force-regularization W]

Prints "name = value" lines (lengths in m); tests/python/test_tutorial_crawl.py recomputes
them from the simulator's logs (--logs writes them) and checks the CoM stays inside the
support polygons.
"""

import argparse
import pathlib

import numpy as np

from wbid.gait.support import edge_distances, support_polygon
from wbid.plots import swing_intervals
from wbid.robots import load_config
from wbid.walk import run_walk

G = 9.81                 # m/s², as the walking controller's
FORCE_REGULARIZATION = 0.5   # w of w ‖f / (m g)‖², run_walk's default, written out: it matters below
DISTANCE, QUICK_DISTANCE = 0.45, 0.15   # m: three gait cycles, or one (CI)


def show(name, value, comment=""):
    """One "name = value" line; arrays as lists of floats at full precision."""
    value = [float(x) for x in value] if np.ndim(value) else float(value)
    print(f"{name} = {value}" + (f"  # {comment}" if comment else ""))


def support_margins(points, feet, contact):
    """Per tick k, the signed distance of points[k] (xy) to the nearest edge of the convex hull
    of the feet in contact (> 0 inside; -inf with fewer than three feet: no polygon to stand
    in). The hull's corner order comes from wbid.gait.support at the first tick of each run of
    one contact set; within the run the edges move with the feet."""
    margins = np.full(len(points), -np.inf)
    changes = np.flatnonzero(np.any(contact[1:] != contact[:-1], axis=1)) + 1
    for a, b in zip(np.concatenate([[0], changes]), np.concatenate([changes, [len(points)]])):
        on = np.flatnonzero(contact[a])
        if len(on) < 3:
            continue
        hull = support_polygon(feet[a, on, :2])                 # counter-clockwise corners
        order = [on[np.argmin(np.linalg.norm(feet[a, on, :2] - v, axis=1))] for v in hull]
        p0 = feet[a:b][:, order, :2]
        edge = np.roll(p0, -1, axis=1) - p0
        inward = np.stack([-edge[..., 1], edge[..., 0]], axis=-1) / np.linalg.norm(edge, axis=-1, keepdims=True)
        margins[a:b] = np.einsum("kei,kei->ke", points[a:b, None, :] - p0, inward).min(axis=1)
    return margins


def walk(distance, priorities, force_regularization):
    """One crawl in MuJoCo; also counts, at the first tick of the first swing, the rows the
    controller holds (tasks and stance constraints), and the priority levels it solves.

    Per tick, run_walk asks the planner for its reference (CoM position, velocity and
    acceleration; the swinging foot's; which feet stand and how loaded), and the controller
    turns it into the QP's content: a foot leaving the ground loses its PointContact (after
    its maximum normal force has ramped to 0) and gains a position FrameTask; at touchdown the
    task goes and the contact comes back. Then one controller.step(q, v) gives the torques."""
    census, levels = {}, set()

    def watch(tick, wc, sol):
        levels.add(len(sol.levels))
        if not census and any(wc.in_swing(f) for f in wc.feet):
            ctrl = wc.ctrl
            census["nv"] = wc.robot.nv
            census["stance"] = sum(ctrl.contact(c).motion_dim for c in ctrl.contact_names)
            census["tasks"] = {name: ctrl.task(name).dim for name in ctrl.task_names}

    result = run_walk("hyq", distance=distance, priorities=priorities, progress=False,
                      force_regularization=force_regularization, callback=watch)
    return result, census, levels


def measure(result):
    """What the summary does not say, from the simulator's logs: the CoM's and the CoP's
    margins in the support polygon, the CoP's distance to the CoM and to the linear inverted
    pendulum's prediction, the CoM's mean height error."""
    L = result.logs
    dt = float(L["t"][1] - L["t"][0])
    # Every channel of a row describes one state (run_walk reads MuJoCo's feet and contacts
    # after mj_step, which computes them at the state it integrates from).
    com, swing_ref, swing_foot = L["com"], L["swing_ref"], L["swing_foot"]
    feet, contact, forces = L["feet"], L["contact"], L["forces"]
    # The polygon of the feet MuJoCo has in contact at that state (not the planned one).
    com_margin = support_margins(com[:, :2], feet, contact)
    # Centre of pressure on the flat floor: the feet's positions weighted by their normal forces.
    fz = forces[:, :, 2]
    cop = np.einsum("kf,kfi->ki", fz, feet[:, :, :2]) / fz.sum(axis=1)[:, None]
    cop_margin = support_margins(cop, feet, contact)
    # Newton and Euler about the CoM, with the body's angular momentum neglected (the linear
    # inverted pendulum): CoP = c_xy - c_z c̈_xy / (g + c̈_z), c̈ by second differences of the
    # simulator's CoM, the floor at z = 0.
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / dt**2          # states 1 … last - 1
    lip = com[1:-1, :2] - (com[1:-1, 2] / (G + acc[:, 2]))[:, None] * acc[:, :2]
    swing_err = np.full(len(com), np.nan)                        # NaN: no foot swings
    k = np.flatnonzero(swing_foot >= 0)
    swing_err[k] = np.linalg.norm(feet[k, swing_foot[k]] - swing_ref[k], axis=1)  # (NaN: no task yet)
    return dict(t=L["t"], com_margin=com_margin, cop=cop, cop_margin=cop_margin, swing_err=swing_err,
                cop_offset=np.linalg.norm(cop - com[:, :2], axis=1),
                cop_lip_err=np.linalg.norm(cop[1:-1] - lip, axis=1),
                com_err_z=L["com"][:, 2] - L["com_ref"][:, 2])


def report(prefix, result, m, levels):
    """The run's figures, as "prefix_name = value" lines."""
    s = result.summary
    show(f"{prefix}_distance", s["distance"], f"m walked, of {s['planned_distance']:.3f} planned")
    show(f"{prefix}_com_err_xy_rms", s["com_err_xy_rms"], "m, |CoM (MuJoCo) - reference| in the floor's plane")
    show(f"{prefix}_com_err_xy_max", s["com_err_xy_max"], "m")
    show(f"{prefix}_com_err_3d_rms", s["com_err_3d_rms"], "m")
    show(f"{prefix}_com_err_z_mean", m["com_err_z"].mean(), "m, the CoM's mean height error (sag < 0)")
    show(f"{prefix}_swing_err_max", s["swing_err_max"], "m, |swing foot site - swing task reference|")
    show(f"{prefix}_foot_slip_max", s["foot_slip_max"], "m, a stance foot site's drift (rolling included)")
    show(f"{prefix}_contact_slip_max", s["contact_slip_max"], "m, the same with the rolling removed")
    show(f"{prefix}_com_margin_min", m["com_margin"].min(), "m, CoM to the support polygon's edges")
    show(f"{prefix}_cop_margin_min", m["cop_margin"].min(), "m, CoP to the support polygon's edges")
    show(f"{prefix}_cop_offset_max", m["cop_offset"].max(), "m, |CoP - CoM| in the floor's plane")
    show(f"{prefix}_cop_lip_err_max", m["cop_lip_err"].max(), "m, |CoP - (c - c_z c̈ / (g + c̈_z))|")
    show(f"{prefix}_qp_failures", s["qp_failures"])
    show(f"{prefix}_levels", sorted(levels), "priority levels per tick (0: one weighted QP)")
    show(f"{prefix}_step_time_median_us", s["step_time_median_us"], "µs, wall time of a step (machine load!)")


def inset(triangle, margin):
    """The triangle shrunk by ``margin`` on every edge: a similar triangle about its incentre."""
    a, b, c = (np.linalg.norm(triangle[(i + 1) % 3] - triangle[(i + 2) % 3]) for i in range(3))
    centre = (a * triangle[0] + b * triangle[1] + c * triangle[2]) / (a + b + c)
    r = min(edge_distances(centre, triangle))   # the inradius
    return centre + (triangle - centre) * max(0.0, 1.0 - margin / r)


def plot(path, runs, margin):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (rw, mw), (rp, mp) = runs["weighted"], runs["priorities"]
    L = rw.logs
    t = L["t"]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.4))
    # (foot index, start, end) of every swing
    swings = [(j, a, b) for j in range(len(rw.feet_names)) for a, b in swing_intervals(t, L["swing_foot"] == j)]

    def shade(ax):
        for j, a, b in swings:
            ax.axvspan(a, b, color=colors[j], alpha=0.12, lw=0)

    # (a) top view of the first gait cycle: each swing's triangle (MuJoCo's feet in contact at
    # mid-swing), its edges moved in by the planned margin, and where the CoM waits (a dot).
    ax = axes[0, 0]
    first = sorted(swings, key=lambda s: s[1])[:len(rw.feet_names)]
    later = [a for _, a, _ in sorted(swings, key=lambda s: s[1])[len(rw.feet_names):]]
    cycle = t <= (later[0] if later else t[-1])
    for j, a, b in first:
        k = int(np.searchsorted(t, 0.5 * (a + b)))
        tri = L["feet"][k, L["contact"][k], :2]
        if len(tri) != 3:
            continue
        ax.plot(*np.vstack([tri, tri[:1]]).T, color=colors[j], lw=0.8)
        small = inset(tri, margin)
        ax.plot(*np.vstack([small, small[:1]]).T, color=colors[j], lw=0.7, ls=":")
        ax.plot(*L["com"][k, :2], "o", color=colors[j], ms=5)
    ax.plot(L["com_ref"][cycle][::10, 0], L["com_ref"][cycle][::10, 1], "k--", lw=1.0, label="CoM reference")
    ax.plot(L["com"][cycle][::10, 0], L["com"][cycle][::10, 1], "r-", lw=1.2, label="CoM (MuJoCo)")
    # Zoomed on the CoM's path: the triangles' inner edges (the diagonals) cross it.
    lo, hi = L["com"][cycle, :2].min(axis=0) - 0.1, L["com"][cycle, :2].max(axis=0) + 0.1
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"first cycle, top view (weighted): the swings' support triangles,\n"
                 f"{1e3 * margin:.0f} mm inside their edges (dotted), the CoM during each swing (dots)", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")

    # (b) CoM's distance to the edges of the polygon of the feet in contact.
    ax = axes[0, 1]
    shade(ax)
    ax.plot(mw["t"][::5], 1e3 * mw["com_margin"][::5], lw=1.0, label="weighted")
    ax.plot(mp["t"][::5], 1e3 * mp["com_margin"][::5], lw=1.0, ls="--", label="priorities")
    ax.axhline(1e3 * margin, color="k", lw=0.7, ls=":", label="planned margin")
    ax.set_ylim(0, 4 * 1e3 * margin)    # on four feet the margin is ≈ 0.3 m, off the scale
    ax.set_xlabel("t (s)")
    ax.set_ylabel("mm")
    ax.set_title("CoM to the nearest edge of the feet in contact (swings shaded)", fontsize=9)
    ax.legend(fontsize=7)

    # (c) CoM tracking error: horizontal and vertical, both runs.
    ax = axes[1, 0]
    shade(ax)
    for r, style, name in ((rw, "-", "weighted"), (rp, "--", "priorities")):
        e = r.logs["com"] - r.logs["com_ref"]
        tt, e = r.logs["t"][::5], e[::5]
        ax.plot(tt, 1e3 * np.hypot(e[:, 0], e[:, 1]), style, color=colors[0], lw=0.9, label=f"|xy|, {name}")
        ax.plot(tt, 1e3 * e[:, 2], style, color=colors[3], lw=0.9, label=f"z, {name}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("mm")
    ax.set_title("CoM (MuJoCo) − reference", fontsize=9)
    ax.legend(fontsize=7, ncol=2)

    # (d) swing-foot error, both runs.
    ax = axes[1, 1]
    shade(ax)
    for m, style, name in ((mw, "-", "weighted"), (mp, "--", "priorities")):
        ax.plot(m["t"][::2], 1e3 * m["swing_err"][::2], style, lw=0.9, label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("mm")
    ax.set_title("swing foot (MuJoCo site) − swing task reference, one state", fontsize=9)
    ax.legend(fontsize=7)

    fig.suptitle(f"HyQ crawl in MuJoCo, {rw.summary['distance']:.2f} m: weights against priorities",
                 fontsize=11)
    fig.tight_layout()
    fig.set_dpi(90)
    fig.canvas.draw()
    # A 256-colour palette keeps the PNG small (the docs' figures are committed).
    from PIL import Image

    Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB").quantize(256).save(path, optimize=True)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"walk {QUICK_DISTANCE} m, one cycle (CI)")
    parser.add_argument("--distance", type=float, default=None, metavar="M", help=f"m to walk (default {DISTANCE})")
    parser.add_argument("--force-regularization", type=float, default=FORCE_REGULARIZATION, metavar="W",
                        help=f"weight of the contact forces' regularisation (default {FORCE_REGULARIZATION})")
    parser.add_argument("--plot", type=pathlib.Path, metavar="PATH", help="write the figure there (PNG)")
    parser.add_argument("--logs", type=pathlib.Path, metavar="PATH", help="write both runs' logs there (.npz)")
    args = parser.parse_args()
    distance = args.distance if args.distance is not None else (QUICK_DISTANCE if args.quick else DISTANCE)

    config = load_config("hyq")     # python/wbid/robot_configs/hyq.toml: gait, gains, checks
    gait, gains = config.gait, config.controller
    show("step_length", gait.step_length, "m per gait cycle (each foot steps once)")
    show("swing_duration", gait.swing_duration, "s")
    show("com_shift_duration", gait.com_shift_duration, "s, on four feet, before each swing")
    show("com_margin_planned", gait.com_margin, "m, the CoM target's distance to the triangle's edges")
    show("kp_com", gains.kp_com, "1/s², CoM task gain")
    show("kp_swing", gains.kp_swing, "1/s², swing task gain")
    w = args.force_regularization
    show("force_regularization", w, "w of w |f / (m g)|², both runs")

    runs, censuses = {}, {}
    for name, priorities in (("weighted", False), ("priorities", True)):
        result, census, levels = walk(distance, priorities, w)
        runs[name] = (result, measure(result))
        censuses[name] = census
        report(name, result, runs[name][1], levels)

    # Counting rows at a swing: with no DoF left over, the CoM, trunk and swing tasks can all be
    # met exactly, whatever their weights.
    census = censuses["weighted"]
    tasks = census["tasks"]                      # {name: rows}; the posture task is left out
    swing = sum(rows for name, rows in tasks.items() if name.startswith("swing_"))
    show("nv", census["nv"], "HyQ's DoF: 6 (base) + 12 (joints)")
    show("rows_stance", census["stance"], "three stance feet x 3")
    show("rows_com_trunk_swing", tasks["com"] + tasks["trunk"] + swing)
    show("redundancy_in_swing", census["nv"] - census["stance"] - tasks["com"] - tasks["trunk"] - swing,
         "DoF left for the posture task")

    # The weighted problem's force regularisation w ‖f/(m g)‖² lowers the CoM's vertical
    # acceleration by ≈ w / (n g) on n feet sharing the weight, which the CoM task's PD holds
    # with an error of that / kp: the weighted CoM sags. With priorities the regularisation
    # joins the lowest level and cannot pull on the CoM.
    n_feet = runs["weighted"][0].logs["contact"].sum(axis=1)
    show("com_sag_predicted", -np.mean(w / (n_feet * G * gains.kp_com)),
         "m, -w / (n g kp) averaged over the ticks (n feet in contact)")

    if args.plot is not None:
        plot(args.plot, runs, gait.com_margin)
    if args.logs is not None:
        keys = ("t", "com", "com_ref", "feet", "foot_omega", "contact", "stance", "swing_foot",
                "swing_ref", "forces")
        np.savez(args.logs, foot_radius=config.foot_radius,
                 **{f"{name}_{k}": r.logs[k] for name, (r, _) in runs.items() for k in keys})


if __name__ == "__main__":
    main()
