"""Pass / fail checks of a simulated walk or stand: the verdict behind ``wbid walk`` exit codes.

A run "fails" when the robot fell, a QP failed, the walk fell short of the planned distance,
the CoM tracking error or the stance-foot slip exceeded its bound, or the torques sat at their
limits for too long. The thresholds are a :class:`RunChecks` (the ``[checks]`` table of a robot
config, see :func:`wbid.robots.load_config`); :func:`failed_checks` compares a run's summary
with them and returns one readable line per failed check, e.g.
``com_err_xy_rms 4.1 mm > 3 mm``; :func:`verdict_line` makes the summary's last line.

The summaries are those of :func:`wbid.walk.run_walk` and :func:`wbid.walk.run_stand` (keys
``fell``, ``qp_failures``, ``distance_fraction``, ``com_err_xy_rms``, ``com_err_xy_max``,
``contact_slip_max`` (walk), ``com_drift`` and ``foot_slip_max`` (stand),
``tau_saturated_fraction``).

Slip: a walk is judged on ``contact_slip_max``, the sliding of the touching point, not on
``foot_slip_max``, the displacement of the foot centre, which includes the rolling of a
spherical foot (5-7 mm per stance on the bundled robots while the sliding is < 0.7 mm). A
standing foot does not roll, so a stand is judged on ``foot_slip_max``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Mapping

__all__ = ["RunChecks", "failed_checks", "describe_checks", "verdict_line", "saturated_fraction"]


@dataclasses.dataclass(frozen=True)
class RunChecks:
    """Thresholds of a successful run (metres, fractions). The defaults have a margin of about
    14x over what the bundled robots (HyQ, Solo12, Go2) achieve on rigid ground (0.5 m walks,
    2 s stands: com_err_xy_rms <= 0.22 mm, com_err_xy_max <= 0.61 mm, contact_slip_max
    <= 0.68 mm, com_drift <= 0.19 mm, max |tau| / limit <= 0.73, distance 99.9 % of planned),
    and still pass HyQ's turning crawl (contact slip 2.6 mm, 0.35 % saturated ticks) and its
    soft-ground crawls (contact slip 4.5 mm); a config's ``[checks]`` table overrides them.

    Attributes:
        min_distance_fraction: walk: the base must cover at least this fraction of the planned
            displacement (measured along it).
        max_com_err_xy_rms: walk: RMS of the horizontal CoM error (simulator vs plan).
        max_com_err_xy: walk: peak horizontal CoM error.
        max_foot_slip: largest slip of a stance foot (walk: ``contact_slip_max``, stand:
            ``foot_slip_max``, see above).
        max_com_drift: stand: distance of the final CoM from the initial one.
        torque_saturation: a tick is "saturated" when some |tau| >= this fraction of its limit.
        max_saturated_fraction: at most this fraction of the ticks may be saturated.
        max_qp_failures: failed QPs allowed (the previous torques are sent on a failure).
        max_velocity_error_fraction: a dynamic gait (``wbid trot``): the error of the base
            velocity averaged over a gait period against the command, RMS over the cruise, as a
            fraction of the commanded speed (``velocity_err_fraction``).
    """

    min_distance_fraction: float = 0.9
    max_com_err_xy_rms: float = 0.003
    max_com_err_xy: float = 0.01
    max_foot_slip: float = 0.01
    max_com_drift: float = 0.003
    torque_saturation: float = 0.99
    max_saturated_fraction: float = 0.05
    max_qp_failures: int = 0
    max_velocity_error_fraction: float = 0.1

    def __post_init__(self):
        for f in dataclasses.fields(self):
            val = getattr(self, f.name)
            if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val) or val < 0:
                raise ValueError(f"checks.{f.name} must be a finite number >= 0, got {val!r}")
        if self.min_distance_fraction > 1.0 or self.torque_saturation > 1.0:
            raise ValueError("checks.min_distance_fraction and checks.torque_saturation must be <= 1")
        if self.max_saturated_fraction > 1.0:
            raise ValueError("checks.max_saturated_fraction must be <= 1")
        if int(self.max_qp_failures) != self.max_qp_failures:
            raise ValueError(f"checks.max_qp_failures must be an integer, got {self.max_qp_failures!r}")

    @classmethod
    def from_table(cls, table: Mapping, source: object = "config") -> "RunChecks":
        """From a TOML ``[checks]`` table; unknown keys and bad values raise ValueError."""
        if not isinstance(table, Mapping):
            raise ValueError(f"{source}: [checks] must be a table")
        unknown = set(table) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ValueError(f"{source}: unknown keys in [checks]: {sorted(unknown)}")
        try:
            return cls(**table)
        except ValueError as e:
            raise ValueError(f"{source}: {e}") from None


def saturated_fraction(tau, limit, ratio: float) -> float:
    """Fraction of the rows of ``tau`` (n, na) where some |tau_j| >= ratio × limit_j (joints
    with a non-positive or infinite limit are ignored)."""
    import numpy as np

    tau = np.asarray(tau, dtype=float)
    limit = np.asarray(limit, dtype=float)
    if tau.ndim != 2 or len(tau) == 0:
        return 0.0
    use = np.isfinite(limit) & (limit > 0)
    if not use.any():
        return 0.0
    sat = np.abs(tau[:, use]) >= ratio * limit[use]
    return float(np.mean(np.any(sat, axis=1)))


def _mm(x: float) -> str:
    return f"{1e3 * x:.3g} mm"


def _pct(x: float) -> str:
    return f"{100 * x:.3g} %"


def failed_checks(summary: Mapping, checks: RunChecks, kind: str = "walk") -> list[str]:
    """One line per failed check of a ``kind`` ("walk" or "stand") run's ``summary``; empty when
    the run passed. A metric missing from the summary is not checked."""
    if kind not in ("walk", "stand", "arm"):
        raise ValueError(f"kind must be 'walk', 'stand' or 'arm', got {kind!r}")
    c, s, out = checks, summary, []
    if s.get("fell"):
        reason = s.get("fall_reason") or ""
        out.append(f"fell ({reason})" if reason else "fell")
    if s.get("qp_failures", 0) > c.max_qp_failures:
        out.append(f"qp_failures {s['qp_failures']} > {int(c.max_qp_failures)}")
    if kind == "walk":
        frac = s.get("distance_fraction")
        if frac is not None and not (frac >= c.min_distance_fraction):  # NaN fails too
            out.append(f"distance {_pct(frac)} of planned < {_pct(c.min_distance_fraction)}")
        for key, bound in (("com_err_xy_rms", c.max_com_err_xy_rms), ("com_err_xy_max", c.max_com_err_xy)):
            if key in s and not (s[key] <= bound):
                out.append(f"{key} {_mm(s[key])} > {_mm(bound)}")
        slip = "contact_slip_max"
    elif kind == "stand":
        if "com_drift" in s and not (s["com_drift"] <= c.max_com_drift):
            out.append(f"com_drift {_mm(s['com_drift'])} > {_mm(c.max_com_drift)}")
        slip = "foot_slip_max"
    else:
        slip = None  # an arm: no feet
    if slip in s and not (s[slip] <= c.max_foot_slip):
        out.append(f"{slip} {_mm(s[slip])} > {_mm(c.max_foot_slip)}")
    vel = s.get("velocity_err_fraction")
    if kind == "walk" and vel is not None and not (vel <= c.max_velocity_error_fraction):
        out.append(f"velocity_err_fraction {_pct(vel)} > {_pct(c.max_velocity_error_fraction)}")
    if "tau_saturated_fraction" in s and not (s["tau_saturated_fraction"] <= c.max_saturated_fraction):
        out.append(f"|tau| >= {c.torque_saturation:g} limit on {_pct(s['tau_saturated_fraction'])} "
                   f"of the ticks > {_pct(c.max_saturated_fraction)}")
    return out


def describe_checks(checks: RunChecks, kind: str = "walk") -> str:
    """The thresholds in one line, as printed in the summary."""
    c = checks
    parts = ([] if kind == "arm" else ["no fall"]) + [f"qp_failures <= {int(c.max_qp_failures)}"]
    if kind == "walk":
        parts += [f"distance >= {_pct(c.min_distance_fraction)} of planned",
                  f"com_err_xy_rms <= {_mm(c.max_com_err_xy_rms)}", f"com_err_xy_max <= {_mm(c.max_com_err_xy)}",
                  f"contact_slip_max <= {_mm(c.max_foot_slip)}"]
    elif kind == "stand":
        parts += [f"com_drift <= {_mm(c.max_com_drift)}", f"foot_slip_max <= {_mm(c.max_foot_slip)}"]
    parts.append(f"|tau| >= {c.torque_saturation:g} limit on <= {_pct(c.max_saturated_fraction)} of the ticks")
    return ", ".join(parts)


def verdict_line(failures: list[str]) -> str:
    """``verdict: ok`` or ``verdict: FAILED (a; b)``."""
    return "verdict: ok" if not failures else f"verdict: FAILED ({'; '.join(failures)})"


def torque_summary(tau, limit, ratio: float) -> dict:
    """tau_ratio_max (largest |τ|/limit), tau_saturated_fraction (:func:`saturated_fraction`) and
    torque_jump_max (largest tick-to-tick change of a joint torque, N m) of the torques ``tau``
    (n, na) sent, n >= 1: the summary entries a stand, a reach and an arm run share."""
    import numpy as np

    tau = np.asarray(tau, dtype=float)
    limit = np.asarray(limit, dtype=float)
    return {
        "tau_ratio_max": float(np.max(np.abs(tau) / limit)),
        "tau_saturated_fraction": saturated_fraction(tau, limit, ratio),
        "torque_jump_max": float(np.abs(np.diff(tau, axis=0)).max()) if len(tau) > 1 else 0.0,
    }
