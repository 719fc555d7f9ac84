"""Figures of the soft-terrain experiments (matplotlib, Agg backend, PNG)."""

from __future__ import annotations

import pathlib
from typing import Sequence

import numpy as np

__all__ = ["plot_stand_comparison", "plot_mismatch", "plot_estimation", "plot_walk_estimation",
           "plot_walk_comparison", "plot_horizon_scan"]

COLORS = ["tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:gray",
          "tab:pink", "tab:olive", "tab:cyan"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def plot_stand_comparison(runs: Sequence, path, title: str = "", foot: str = "lf_foot"):
    """Standing runs (:class:`~wbid.soft.experiments.StandRun`) on one figure: CoM error, base
    height, roll and pitch, and ``foot``'s penetration (simulator solid, controller's propagated
    penetration dashed)."""
    plt = _plt()
    fig, ax = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    for i, r in enumerate(runs):
        L, c = r.logs, COLORS[i % len(COLORS)]
        t = L["t"]
        e = np.linalg.norm(L["com"] - L["com_ref"], axis=1)
        ax[0].plot(t, 1e3 * e, color=c, lw=1, label=r.label)
        ax[1].plot(t, 1e3 * (L["base_pos"][:, 2] - L["base_pos"][0, 2]), color=c, lw=1)
        ax[2].plot(t, np.degrees(L["rpy"][:, 0]), color=c, lw=1)
        ax[3].plot(t, np.degrees(L["rpy"][:, 1]), color=c, lw=1)
        j = list(r.feet).index(foot)
        ax[4].plot(t, 1e3 * L["pen"][:, j], color=c, lw=1)
        if np.any(np.isfinite(L["pen_model"][:, j])):
            ax[4].plot(t, 1e3 * L["pen_model"][:, j], color=c, lw=1, ls="--")
    for a in ax:
        a.axvline(runs[0].transient, color="k", lw=0.5, ls=":")
        a.grid(alpha=0.3)
    ax[0].set_ylabel("|CoM − ref| (mm)")
    ax[0].set_yscale("log")
    ax[0].set_ylim(bottom=1e-2)
    ax[1].set_ylabel("base z − z₀ (mm)")
    ax[2].set_ylabel("roll (deg)")
    ax[3].set_ylabel("pitch (deg)")
    ax[4].set_ylabel(f"{foot} pen. (mm)\nsim —, model --")
    ax[4].set_xlabel("t (s)  (metrics after the dotted line)")
    ax[0].legend(fontsize=7, loc="upper right")
    fig.suptitle(title or runs[0].disturbance.describe())
    fig.tight_layout()
    return _save(fig, path)


def plot_mismatch(rows: Sequence[dict], path, metrics=("com_err_rms", "base_z_ptp", "roll_ptp", "slip_max"),
                  scale=(1e3, 1e3, 1.0, 1e3), units=("mm", "mm", "deg", "mm")):
    """Grouped bars: one group per disturbance (``row["disturbance"]``), one bar per label."""
    plt = _plt()
    dists = list(dict.fromkeys(r["disturbance"] for r in rows))
    labels = list(dict.fromkeys(r["label"] for r in rows))
    fig, ax = plt.subplots(1, len(metrics), figsize=(4 * len(metrics), 4.2))
    w = 0.8 / len(labels)
    for k, (m, s, u) in enumerate(zip(metrics, scale, units)):
        for i, lab in enumerate(labels):
            vals = [next((s * r[m] for r in rows if r["label"] == lab and r["disturbance"] == d), np.nan)
                    for d in dists]
            ax[k].bar(np.arange(len(dists)) + (i - (len(labels) - 1) / 2) * w, vals, w,
                      label=lab, color=COLORS[i % len(COLORS)])
        ax[k].set_xticks(range(len(dists)))
        ax[k].set_xticklabels(dists, fontsize=7)
        ax[k].set_title(f"{m} ({u})", fontsize=9)
        ax[k].set_yscale("log")
        ax[k].grid(alpha=0.3, axis="y")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def plot_estimation(run, truth: dict, path, title: str = "online stiffness estimation"):
    """Estimated K and D per foot vs time, true values dashed, ±20 % band on K."""
    plt = _plt()
    L = run.logs
    t = L["t"]
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for j, f in enumerate(run.feet):
        c = COLORS[j]
        kt, dt_ = truth[f]
        ax[0].plot(t, L["k_est"][:, j], color=c, lw=1.2, label=f"{f} (true {kt:.3g})")
        ax[0].axhline(kt, color=c, ls="--", lw=0.8)
        ax[0].fill_between([t[0], t[-1]], 0.8 * kt, 1.2 * kt, color=c, alpha=0.08)
        ax[0].plot(t, L["stiffness"][:, j], color=c, lw=0.8, ls=":")
        ax[1].plot(t, L["d_est"][:, j], color=c, lw=1.2)
        ax[1].axhline(dt_, color=c, ls="--", lw=0.8)
    ax[0].set_yscale("log")
    ax[0].set_ylabel("K (N/m)\nestimate —, true --, controller ···")
    ax[1].set_yscale("log")
    ax[1].set_ylabel("D (N s/m)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend(fontsize=7, loc="lower right")
    for a in ax:
        a.grid(alpha=0.3, which="both")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_walk_estimation(result, path, patch_x0: float, title: str = "walking onto a soft patch"):
    """Walk with the estimator: K estimate per foot vs time with MuJoCo's actual contact K_eq
    (dots, only while in contact) and the feet's x relative to the patch edge."""
    plt = _plt()
    L = result.logs
    t = L["t"][: len(L["k_est"])]
    fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for j, f in enumerate(result.feet_names):
        c = COLORS[j]
        ax[0].plot(t, L["k_est"][:, j], color=c, lw=1.2, label=f)
        kt = L["k_true"][:, j]
        ax[0].plot(t[::20], kt[::20], ".", color=c, ms=2)
        ax[1].plot(t, L["feet"][: len(t), j, 0] - patch_x0, color=c, lw=1)
    ax[0].set_yscale("log")
    ax[0].set_ylim(5e2, 3e5)
    ax[0].set_ylabel("K (N/m)\nestimate —, MuJoCo K_eq ·")
    ax[1].axhline(0, color="k", lw=0.8)
    ax[1].set_ylabel("foot x − patch edge (m)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3, which="both")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_walk_comparison(results: dict, path, title: str = "crawl on soft ground"):
    """CoM error and base height of several walks (label → WalkResult)."""
    plt = _plt()
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for i, (lab, r) in enumerate(results.items()):
        L, c = r.logs, COLORS[i % len(COLORS)]
        e = np.linalg.norm(L["com"] - L["com_ref"], axis=1)
        ax[0].plot(L["t"], 1e3 * e, color=c, lw=0.8, label=lab)
        ax[1].plot(L["t"], 1e3 * (L["base_height"] - L["base_height"][0]), color=c, lw=0.8)
    ax[0].set_ylabel("|CoM − ref| (mm)")
    ax[0].set_yscale("log")
    ax[0].set_ylim(bottom=1e-2)
    ax[1].set_ylabel("base z − z₀ (mm)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_horizon_scan(rows: Sequence[dict], path, title: str = "preview horizon scan"):
    """One panel per scenario (``row["disturbance"]``): CoM RMS (``row["com_rms"]``, m) against the
    horizon (``row["horizon"]``, s) per position task (``row["task"]``), the rigid controller
    (horizon None) as a horizontal line; runs that fell are crossed."""
    plt = _plt()
    scenarios = list(dict.fromkeys(r["disturbance"] for r in rows))
    fig, ax = plt.subplots(1, len(scenarios), figsize=(3.6 * len(scenarios), 3.8), squeeze=False)
    for a, sc in zip(ax[0], scenarios):
        mine = [r for r in rows if r["disturbance"] == sc]
        for r in mine:
            if r["horizon"] is None:
                a.axhline(1e3 * r["com_rms"], color="k", ls="--", lw=1,
                          label="rigid" + (" (fell)" if r["fell"] else ""))
        for i, task in enumerate(dict.fromkeys(r["task"] for r in mine if r["horizon"] is not None)):
            pts = sorted((r["horizon"], r["com_rms"], r["fell"]) for r in mine
                         if r["horizon"] is not None and r["task"] == task)
            T, e, fell = (np.array(v) for v in zip(*pts))
            c = COLORS[(i + 1) % len(COLORS)]
            a.plot(1e3 * T, 1e3 * e, "o-", color=c, lw=1, ms=4, label=f"compliant, {task} task")
            a.plot(1e3 * T[fell], 1e3 * e[fell], "x", color="k", ms=9)
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel("horizon T (ms)")
        a.set_title(sc, fontsize=9)
        a.grid(alpha=0.3, which="both")
    ax[0, 0].set_ylabel("CoM RMS error (mm)  (× fell)")
    ax[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)
