"""Figures of a simulated walk (matplotlib, Agg backend: no display needed).

    from wbid.walk import run_walk
    from wbid.plots import plot_walk
    result = run_walk("hyq", distance=1.0)
    plot_walk(result, "walk.png")

All curves come from the simulator logs of :class:`wbid.walk.WalkResult` (CoM of the simulated
configuration, MuJoCo foot sites and contact forces) next to the planner's references.
"""

from __future__ import annotations

import pathlib

import numpy as np

__all__ = ["plot_reach", "plot_walk", "swing_intervals"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def swing_intervals(t: np.ndarray, flags: np.ndarray) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of the runs where ``flags`` is True."""
    flags = np.asarray(flags, dtype=bool)
    if not len(flags):
        return []
    d = np.diff(np.concatenate([[0], flags.astype(int), [0]]))
    starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0] - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends)]


def plot_walk(result, path: str | pathlib.Path, every: int = 5, dpi: int = 110) -> pathlib.Path:
    """Write a 3 x 2 figure of ``result`` (a :class:`wbid.walk.WalkResult`) to ``path``:

    (a) top view: CoM (sim) vs reference over the support polygons of the swing phases (a crawl's
    three feet, a biped's stance sole), footholds;
    (b) CoM tracking error (x, y, z) vs time; (c) foot heights, swing phases shaded;
    (d) vertical contact forces from the simulator, each foot's swing shaded in its colour;
    (e) joint torques divided by their limits (±1 = limit); (f) controller step time.
    ``every``: plot one tick in ``every``. Returns the path written.
    """
    plt = _pyplot()
    L = result.logs
    t = L["t"]
    s = slice(None, None, max(1, int(every)))
    names = list(result.feet_names)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(3, 2, figsize=(14, 12))
    summ = result.summary
    fig.suptitle(
        f"{result.title}: "
        f"{summ['distance']:.2f} m in {summ['duration']:.1f} s, CoM err RMS "
        f"{1e3 * summ['com_err_xy_rms']:.1f} mm (xy), max slip {1e3 * summ['foot_slip_max']:.1f} mm, "
        f"QP failures {summ['qp_failures']}" + (", FELL" if summ["fell"] else "")
    )

    # (a) top view
    ax = axes[0, 0]
    sf = L["swing_foot"]
    for poly, t0 in zip(L["support"], L["support_t"]):
        k = min(np.searchsorted(t, t0), len(t) - 1)
        if sf[k] >= 0:  # a swing's support (three legs of a crawl, a biped's stance sole)
            c = colors[int(sf[k]) % len(colors)]
            ax.fill(poly[:, 0], poly[:, 1], color=c, alpha=0.04, lw=0)
            ax.plot(*np.vstack([poly, poly[:1]]).T, color=c, alpha=0.35, lw=0.6)
    ax.plot(L["com_ref"][s, 0], L["com_ref"][s, 1], "k--", lw=1.0, label="CoM reference")
    ax.plot(L["com"][s, 0], L["com"][s, 1], "r-", lw=1.2, label="CoM (sim)")
    stance_now = L["contact"] & L["stance"]
    for j, n in enumerate(names):
        pts = L["feet"][stance_now[:, j], j, :2]
        if len(pts):
            ax.plot(pts[::50, 0], pts[::50, 1], ".", ms=3, color=colors[j % len(colors)], label=n)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("top view: CoM over the swings' support polygons")
    ax.legend(fontsize=7, loc="best")

    def shade(ax, per_foot=False):
        for j in range(len(names)):
            for a, b in swing_intervals(t, sf == j):
                ax.axvspan(a, b, color=colors[j % len(colors)] if per_foot else "0.85",
                           alpha=0.15 if per_foot else 0.5, lw=0)

    # (b) CoM error
    ax = axes[0, 1]
    err = 1e3 * (L["com"] - L["com_ref"])
    shade(ax)
    for i, lab in enumerate("xyz"):
        ax.plot(t[s], err[s, i], lw=0.9, label=f"{lab}")
    ax.set_ylabel("CoM − reference (mm)")
    ax.set_xlabel("t (s)")
    ax.set_title("CoM tracking error (grey: swing phases)")
    ax.legend(fontsize=7)

    # (c) foot heights
    ax = axes[1, 0]
    shade(ax, per_foot=True)
    for j, n in enumerate(names):
        ax.plot(t[s], 1e3 * L["feet"][s, j, 2], lw=0.9, color=colors[j % len(colors)], label=n)
    ref = L["swing_ref"]
    ax.plot(t[s], 1e3 * ref[s, 2], "k--", lw=0.7, label="swing reference")
    ax.set_ylabel("foot height (mm)")
    ax.set_xlabel("t (s)")
    ax.set_title("foot heights (sim sites), swings shaded")
    ax.legend(fontsize=7, ncol=2)

    # (d) contact forces
    ax = axes[1, 1]
    shade(ax, per_foot=True)
    for j, n in enumerate(names):
        ax.plot(t[s], L["forces"][s, j, 2], lw=0.9, color=colors[j % len(colors)], label=f"{n} Fz")
    ft = np.linalg.norm(L["forces"][:, :, :2], axis=2)
    ax.plot(t[s], ft[s].max(axis=1), "k:", lw=0.7, label="max |F_t|")
    ax.set_ylabel("force (N)")
    ax.set_xlabel("t (s)")
    ax.set_title("contact forces (simulator), swings shaded")
    ax.legend(fontsize=7, ncol=2)

    # (e) torques vs limits
    ax = axes[2, 0]
    ratio = L["tau"] / result.effort_limit
    for i in range(ratio.shape[1]):
        ax.plot(t[s], ratio[s, i], lw=0.6)
    ax.axhline(1.0, color="r", ls="--", lw=0.8)
    ax.axhline(-1.0, color="r", ls="--", lw=0.8)
    m = float(np.abs(ratio).max()) if ratio.size else 1.0
    ax.set_ylim(-1.1 * max(m, 0.05), 1.1 * max(m, 0.05))
    ax.set_ylabel("τ / τ_max")
    ax.set_xlabel("t (s)")
    ax.set_title(f"joint torques / limits (max {m:.2f}; limits ±1 in red)")

    # (f) step time
    ax = axes[2, 1]
    ax.plot(t[s], L["step_time"][s], lw=0.5)
    ax.set_yscale("log")
    ax.set_ylabel("controller step (µs)")
    ax.set_xlabel("t (s)")
    ax.set_title(f"controller step time: median {summ['step_time_median_us']:.0f} µs, "
                 f"p99 {summ['step_time_p99_us']:.0f} µs")

    fig.tight_layout(rect=(0, 0, 1, 0.97))
    path = pathlib.Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_reach(results: dict, path: str | pathlib.Path, dpi: int = 110) -> pathlib.Path:
    """Reach runs side by side (``{label: StandResult}``, e.g. weights and priorities): the CoM's
    horizontal distance from its start, the hand's distance to its target, the largest
    |τ|/limit of each tick."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.5), sharex=True)
    for label, r in results.items():
        t, com = r.logs["t"], r.logs["com"][:, :2]
        if r.summary.get("fell") and len(t):
            label = f"{label} (fell at {t[-1]:.2f} s)"
        limit = np.asarray(r.logs["effort_limit"])
        axes[0].plot(t, 1e3 * np.linalg.norm(com - com[0], axis=1), label=label)
        axes[1].plot(t, r.logs["hand_err"], label=label)
        axes[2].plot(t, np.max(np.abs(r.logs["tau"]) / limit, axis=1), label=label, lw=0.8)
    axes[0].set_ylabel("CoM from start, xy (mm)")
    axes[0].set_yscale("symlog", linthresh=0.1)
    axes[1].set_ylabel("hand to target (m)")
    axes[2].set_ylabel("max |τ| / limit")
    axes[2].set_xlabel("t (s)")
    axes[0].legend()
    robot = next(iter(results.values())).robot
    axes[0].set_title(f"{robot}: a hand reaching while balancing (MuJoCo)")
    fig.tight_layout()
    path = pathlib.Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
