"""Results of the simulated walks and stands: logs, summary metrics, checks and verdict."""

from __future__ import annotations

import dataclasses
import pathlib
from typing import Optional

import numpy as np

from . import checks as _checks
from .gait import CrawlParams

__all__ = ["ArmResult", "WalkResult", "StandResult", "format_summary"]


class _Judged:
    """The verdict of a result with a ``summary``, its ``checks`` and a ``kind`` ("walk" or
    "stand", which selects the checks that apply: see :mod:`wbid.checks`)."""

    @property
    def failed_checks(self) -> list[str]:
        """One line per failed check (fall, QP failures, distance, CoM error or drift, slip,
        torque saturation), empty when the run passed."""
        return _checks.failed_checks(self.summary, self.checks, self.kind)

    @property
    def ok(self) -> bool:
        """No failed check."""
        return not self.failed_checks

    @property
    def verdict(self) -> str:
        return _checks.verdict_line(self.failed_checks)

    def _with_verdict(self, title: str) -> str:
        return (f"{format_summary(self.summary, title=title)}\n"
                f"  checks: {_checks.describe_checks(self.checks, self.kind)}\n{self.verdict}")


@dataclasses.dataclass
class WalkResult(_Judged):
    """Logs and summary of one :func:`run_walk`.

    ``logs`` (numpy arrays, one row per control tick, ``nf`` feet in ``feet_names`` order):
    t (plan time), com (MuJoCo's robot CoM), com_ref, com_vel, base_pos, base_height,
    feet (n, nf, 3: MuJoCo foot sites), foot_omega (n, nf, 3: foot angular velocities, world),
    swing_ref (n, 3: the swing task's reference, NaN when no foot swings; swing_refs (n, nf, 3):
    every foot's, NaN when it does not swing), swing_foot (index in
    ``feet_names`` or -1), stance and load (n, nf: planned), contact (n, nf: MuJoCo contact),
    forces (n, nf, 3: MuJoCo, ground on foot, world), ctrl_forces (n, nf, 3: the QP's),
    tau (n, na: torques sent), qp_ok (n), step_time and solve_time (n, µs: ``sol.timings``),
    support (list of (k, 2) support polygons, one per phase, starting at ``support_t``),
    touchdowns (list of (t, foot, t − planned end) of the early touchdowns reported).

    ``summary``: see :func:`run_walk`. ``checks``: the pass/fail thresholds (default: the robot
    config's ``[checks]``); :attr:`failed_checks` lists the failed ones, :attr:`ok` is True when
    there is none (the ``wbid walk`` exit code).
    """

    robot: str
    formulation: str
    solver: str
    com_level: str
    params: CrawlParams
    feet_names: tuple
    effort_limit: np.ndarray
    logs: dict
    summary: dict
    video_path: Optional[pathlib.Path] = None
    checks: _checks.RunChecks = dataclasses.field(default_factory=_checks.RunChecks)
    gait: Optional[str] = None  # a dynamic gait's name (trot, pace, bound); None: the robot's walk
    kind = "walk"

    @property
    def title(self) -> str:
        """"go2 trot (reduced, daqp, CoM acceleration)": the robot, the gait, the controller."""
        return f"{self.robot} {self.gait or 'walk'} ({self.formulation}, {self.solver}, CoM {self.com_level})"

    def format_summary(self) -> str:
        """The summary, the thresholds and the verdict (last line)."""
        return self._with_verdict(self.title)


@dataclasses.dataclass
class StandResult(_Judged):
    """Logs and summary of one :func:`run_stand`; like :class:`WalkResult`, ``failed_checks``,
    ``ok`` and ``verdict`` judge it against ``checks``."""

    robot: str
    logs: dict
    summary: dict
    checks: _checks.RunChecks = dataclasses.field(default_factory=_checks.RunChecks)
    title: str = "stand"  # or "reach (priorities)", "reach (weights)"
    kind = "stand"

    def format_summary(self) -> str:
        """The summary, the thresholds and the verdict (last line)."""
        return self._with_verdict(f"{self.robot} {self.title}")


@dataclasses.dataclass
class ArmResult(StandResult):
    """Logs and summary of one :func:`wbid.arm.run_arm` (judged as an arm: QP failures, torque
    saturation)."""

    kind = "arm"


_UNITS = {
    "distance": "m", "mean_speed": "m/s", "duration": "s", "wall_time": "s",
    "com_err_xy_max": "m", "com_err_xy_rms": "m", "com_err_3d_max": "m", "com_err_3d_rms": "m",
    "dcm_err_xy_max": "m", "dcm_err_xy_rms": "m",
    "swing_err_max": "m", "foot_slip_max": "m", "contact_slip_max": "m", "step_time_median_us": "µs",
    "step_time_p99_us": "µs", "base_height_min": "m", "base_height_max": "m", "base_z_ptp": "m",
    "base_roll_ptp": "rad", "base_pitch_ptp": "rad",
    "base_drift": "m", "hand_track_err_rms": "m", "hand_track_err_max": "m", "joint_err_rms": "rad", "joint_err_max": "rad", "hand_err_start": "m", "hand_err_min": "m", "hand_err_final": "m", "torque_jump_max": "N m", "estimate_error_xy": "m", "planned_distance": "m", "com_drift": "m",
}


def format_summary(summary: dict, title: str = "summary") -> str:
    lines = [title]
    width = max(len(k) for k in summary) if summary else 0
    for k, val in summary.items():
        unit = _UNITS.get(k, "")
        if val is None:
            s = "n/a"
        elif isinstance(val, float):
            s = f"{val:.4g}"
        elif isinstance(val, np.ndarray):
            s = np.array2string(val, precision=2, suppress_small=True, max_line_width=200)
        elif isinstance(val, dict):
            s = ", ".join(
                f"{kk}: {np.array2string(np.asarray(vv), precision=1, suppress_small=True)}"
                if not isinstance(vv, float) else f"{kk}: {vv:.4g}"
                for kk, vv in val.items()
            )
        else:
            s = str(val)
        lines.append(f"  {k:<{width}}  {s} {unit}".rstrip())
    return "\n".join(lines)


def _config_checks(config) -> _checks.RunChecks:
    """The config's pass/fail thresholds (defaults for a config object without them)."""
    return getattr(config, "checks", None) or _checks.RunChecks()


def _trot_checks(config) -> _checks.RunChecks:
    """A dynamic gait's thresholds: the config's ``[trot_checks]``, else :data:`wbid.robots.TROT_CHECKS`."""
    from .robots import TROT_CHECKS

    return getattr(config, "trot_checks", None) or TROT_CHECKS


def _distance_fraction(base_pos: np.ndarray, planner) -> Optional[float]:
    """Base displacement along the planned one (xy, start to end of the plan), as a fraction of
    it; None when the plan does not move. A turning walk's planned displacement is the chord of
    its arc, so this is not fooled by the heading (unlike the x displacement)."""
    planned = planner.planned_chord()
    norm2 = float(planned @ planned)
    if norm2 < 1e-12 or len(base_pos) == 0:
        return None
    return float((base_pos[-1, :2] - base_pos[0, :2]) @ planned / norm2)


def _walk_summary(metrics, logs, wc, planner, fell, fall_reason, wall, feet_names) -> dict:
    """The summary of :func:`wbid.walk.run_walk`: the streaming ``metrics``
    (:class:`wbid.walk_metrics.WalkMetrics`) plus the walk's extent and counters."""
    m = metrics.summary()
    base0 = metrics.base_first if metrics.base_first is not None else np.zeros(3)
    base1 = metrics.base_last if metrics.base_last is not None else base0
    distance = float(base1[0] - base0[0])
    duration = float(metrics.t_last - metrics.t0) if metrics.n else 0.0
    return {
        "distance": distance,
        "planned_distance": float(planner.planned_distance),
        "distance_fraction": _distance_fraction(np.array([base0, base1]), planner),
        "duration": duration,
        "mean_speed": distance / duration if duration > 0 else 0.0,
        **{k: m[k] for k in ("com_err_xy_max", "com_err_xy_rms", "com_err_3d_max", "com_err_3d_rms",
                             "swing_err_max", "tau_ratio_max", "tau_saturated_fraction", "foot_slip_max")},
        "foot_slip": {f: float(x) for f, x in zip(feet_names, metrics.slip)},
        **{k: m[k] for k in ("contact_slip_max", "stance_contact_lost_ticks", "friction_used_max",
                             "sim_friction_used_max", "torque_jump_max")},
        "early_touchdowns": len(logs["touchdowns"]),
        "qp_failures": int(wc.failures),
        "qp_relaxed": int(wc.relaxed),
        "qp_damping": int(wc.damping_mode),
        "stale_ticks_max": int(wc.stale_max),
        **{k: m[k] for k in ("step_time_median_us", "step_time_p99_us", "base_height_min",
                             "base_height_max", "base_z_ptp", "base_roll_ptp", "base_pitch_ptp")},
        "fell": bool(fell),
        "fall_reason": fall_reason,
        "ticks": metrics.n,
        "wall_time": wall,
    }
