"""Standing balance in MuJoCo, and the settled start shared with the walk.

:func:`settled_configuration` spawns the robot with its feet already pressed into the (soft)
simulated ground by their static penetration, otherwise it drops ≈ 2 mm (HyQ) and the feet slide
while it lands.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from . import checks as _checks
from .reach import Reach
from .robots import RobotConfig, load_config, reference_configuration
from .walk_controller import GRAVITY, WalkController
from .walk_results import StandResult, _config_checks

__all__ = ["fall_reason", "run_stand", "settled_configuration"]


def fall_reason(sim, nominal_height: float, t: float) -> str:
    """Why the simulated robot has fallen at time ``t`` ("" if it has not): base height outside
    [0.5, 1.5] x nominal, or a body other than a foot touching the ground."""
    h = sim.base_height()
    if not (0.5 * nominal_height < h < 1.5 * nominal_height):
        return f"base height {h:.3f} m at t = {t:.3f} s"
    if sim.non_foot_ground_contact():
        return f"non-foot ground contact at t = {t:.3f} s"
    return ""


def _make_sim(config: RobotConfig, sim=None):
    from .sim import MujocoSim

    return sim if sim is not None else MujocoSim(config)


def settled_configuration(sim, config: RobotConfig, q0: Optional[np.ndarray] = None,
                          probe_duration: float = 0.3, controller_factory=None,
                          **controller_kw) -> np.ndarray:
    """Standing configuration with the feet already pressed into the (soft) simulated ground by
    their static penetration.

    Spawning with the feet just touching, the robot first drops by the penetration (≈ 2 mm for
    HyQ on the default floor) and the feet slide inward by ≈ 4 mm while it lands. To avoid that,
    a standing controller is run for ``probe_duration`` from ``q0`` (default: the reference
    configuration), the mean sinking of the foot centres is measured and ``q0`` is returned
    lowered by it. The simulator is left reset to the returned configuration.
    """
    q0 = reference_configuration(config, sim.pin_model) if q0 is None else np.array(q0, dtype=float)
    sim.reset(q0)
    wc = (controller_factory or WalkController)(config, sim.urdf_text, **controller_kw)
    q, v = sim.state()
    _, feet0 = wc.start(q, v, q_posture=q0)
    for _ in range(int(round(probe_duration / sim.timestep))):
        q, v = sim.state()
        tau, _ = wc.step(q, v)
        sim.step(tau)
    feet = sim.foot_positions()
    sink = float(np.mean([feet0[f][2] - feet[f][2] for f in wc.feet]))
    q = q0.copy()
    q[2] -= max(0.0, sink)
    sim.reset(q)
    return q


def run_stand(
    config_name: RobotConfig | str = "hyq",
    duration: float = 2.0,
    formulation: str = "reduced",
    solver: Optional[str] = None,
    com_level: str = "acceleration",
    verbose: bool = True,
    progress: bool = False,
    settled_start: bool = True,
    sim=None,
    stop_on_fall: bool = True,
    reach: Optional[Reach] = None,
    priorities: bool = False,
) -> StandResult:
    """Standing balance: all feet in contact, CoM and trunk orientation held at the initial
    (SRDF "standing") pose for ``duration`` seconds (at least one tick). With ``verbose`` prints
    the final torques (vs limits), the contact forces (simulator vs controller), then the
    summary and its verdict. A fall (as in :func:`run_walk`) ends the run when ``stop_on_fall``.

    ``reach``: a hand also reaches for a target (:class:`wbid.reach.Reach`, ``wbid reach``);
    ``priorities``: strict priorities (CoM ≻ trunk ≻ hand ≻ posture) instead of weights.

    Summary: duration (simulated, s), com_drift, base_drift (m), tau_ratio_max,
    tau_saturated_fraction (see :func:`run_walk`), torque_jump_max (largest tick-to-tick change
    of a joint torque, N m), total_fz_over_mg (final), foot_slip_max (largest horizontal foot
    displacement from the start), qp_failures, step_time_*, fell, fall_reason, ticks; with a
    reach also com_err_xy_max (largest horizontal CoM distance from the start), hand_err_start,
    hand_err_min, hand_err_final (m). ``result.failed_checks`` / ``result.ok`` judge it against
    ``config.checks``. Raises ValueError for a non-finite or non-positive ``duration``."""
    if not (math.isfinite(float(duration)) and duration > 0):
        raise ValueError(f"duration must be a finite number > 0 (s), got {duration!r}")
    config = load_config(config_name) if isinstance(config_name, str) else config_name
    sim = _make_sim(config, sim)
    ckw = dict(formulation=formulation, solver=solver, com_level=com_level)
    q0 = settled_configuration(sim, config, **ckw) if settled_start else reference_configuration(config, sim.pin_model)
    sim.reset(q0)
    extra = {} if reach is None else dict(joint_limits=reach.joint_limits(),
                                          hierarchy_tolerance=reach.hierarchy_tolerance)
    wc = WalkController(config, sim.urdf_text, priorities=priorities, **extra, **ckw)
    q, v = sim.state()
    com0, feet0 = wc.start(q, v, q_posture=q0)
    hand = reach.add_to(wc) if reach is not None else None
    n = max(1, int(round(duration / sim.timestep)))
    feet = wc.feet
    nominal_height = sim.base_height()
    fell, why = False, ""  # why: the fall's reason
    keys = ("t", "com", "tau", "forces", "ctrl_forces", "base_height", "step_time", "feet", "hand_err")
    logs = {k: [] for k in keys}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, desc=f"{config.name} stand", unit="tick", mininterval=0.5)
    for i in range(n):
        q, v = sim.state()
        tau, sol = wc.step(q, v)
        cf = wc.ctrl.contact_forces() if sol.ok else {}
        logs["t"].append(i * sim.timestep)
        logs["com"].append(np.array(wc.ctrl.state.com))
        logs["tau"].append(tau)
        logs["ctrl_forces"].append(np.array([cf.get(f, np.zeros(3))[:3] for f in feet]))  # a sole's: its wrench
        logs["base_height"].append(float(q[2]))
        logs["step_time"].append(float(sol.timings.total))
        logs["hand_err"].append(hand.error() if hand is not None else np.nan)
        sim.step(tau)
        # mj_step computed the feet and the contact forces (under tau) of this tick's state
        # before integrating: read now, not before the step (the last tick's).
        contacts, positions = sim.foot_contacts(), sim.foot_positions()
        logs["forces"].append(np.array([contacts[f][1] for f in feet]))
        logs["feet"].append(np.array([positions[f] for f in feet]))
        if bar is not None:
            bar.update(1)
        reason = fall_reason(sim, nominal_height, i * sim.timestep)
        if reason:
            fell, why = True, reason
        if fell and stop_on_fall:
            break
    if bar is not None:
        bar.close()
    logs = {k: np.asarray(v) for k, v in logs.items()}
    logs["effort_limit"] = np.array(wc.robot.effort_limit)
    checks = _config_checks(config)
    summary = _summary(logs, wc, sim.timestep, com0, q0, checks)
    summary.update(qp_failures=int(wc.failures), fell=bool(fell), fall_reason=why, ticks=len(logs["t"]))
    if hand is not None:
        summary.update(_reach_summary(logs))
    title = "stand" if reach is None else f"reach ({'priorities' if priorities else 'weights'})"
    result = StandResult(config.name, logs, summary, checks=checks, title=title)
    if verbose and len(logs["t"]):
        _print_final(result, wc)
    return result


def _summary(logs: dict, wc, dt: float, com0, q0, checks) -> dict:
    n = len(logs["t"])
    if not n:
        return {"duration": 0.0}
    limit = np.array(wc.robot.effort_limit)
    com, tau = logs["com"], logs["tau"]
    feet_xy = logs["feet"][:, :, :2]
    return {
        "duration": n * dt,
        "com_drift": float(np.linalg.norm(com[-1] - com0)),
        "base_drift": float(abs(logs["base_height"][-1] - q0[2])),
        **_checks.torque_summary(tau, limit, checks.torque_saturation),
        "total_fz_over_mg": float(logs["forces"][-1][:, 2].sum() / (wc.mass * GRAVITY)),
        "foot_slip_max": float(np.max(np.linalg.norm(feet_xy - feet_xy[0], axis=2))),
        "step_time_median_us": float(np.median(logs["step_time"])),
        "step_time_p99_us": float(np.percentile(logs["step_time"], 99)),
    }


def _reach_summary(logs: dict) -> dict:
    com_xy, err = logs["com"][:, :2], logs["hand_err"]
    if not len(err):
        return {}
    return {
        "com_err_xy_max": float(np.max(np.linalg.norm(com_xy - com_xy[0], axis=1))),
        "hand_err_start": float(err[0]),
        "hand_err_min": float(err.min()),
        "hand_err_final": float(err[-1]),
    }


def _print_final(result: StandResult, wc) -> None:
    logs, feet = result.logs, wc.feet
    limit = np.array(wc.robot.effort_limit)
    print(f"{result.robot} {result.title}, final state")
    print("  final torques (N m)  [|tau|/limit]:")
    for name, tq, lim in zip(wc.robot.actuated_joint_names, logs["tau"][-1], limit):
        print(f"    {name:<18} {tq:9.3f}  [{abs(tq) / lim:5.3f}]")
    print("  contact forces (N)   simulator (x, y, z)          controller (x, y, z):")
    for j, f in enumerate(feet):
        fs, fc = logs["forces"][-1][j], logs["ctrl_forces"][-1][j]
        print(f"    {f:<10} {fs[0]:8.2f} {fs[1]:8.2f} {fs[2]:8.2f}    {fc[0]:8.2f} {fc[1]:8.2f} {fc[2]:8.2f}")
    print(result.format_summary())  # last: it ends with the verdict
