"""BaseEstimator: base pose and twist of a legged robot from its IMU and leg kinematics.

Per sensor sample (:class:`wbid.sim.sensors.SensorReading`, or anything with the same fields):

1. IMU prediction of the error-state EKF (:class:`~wbid.estimation.ekf.BaseEKF`);
2. leg kinematics at the measured joints and quasi-static foot forces from the measured torques
   (:class:`~wbid.estimation.leg_kinematics.LegKinematics`);
3. contact states from the planned stance and those forces, with hysteresis
   (:class:`~wbid.estimation.contact.ContactEstimator`);
4. stance feet: a spherical foot's centre is moved by its rolling (ω_foot × r ẑ dt); a foot that
   just touched down is anchored where the kinematics put it; the others are measurements.

The odometry frame is the world frame of the state given to :meth:`BaseEstimator.reset`.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
import pinocchio as pin

from .contact import ContactEstimator, StanceLike
from .ekf import GRAVITY, BaseEKF
from .leg_kinematics import LegKinematics
from .params import EstimatorParams

__all__ = ["BaseEstimator"]

_REFERENCE_DT = 1e-3  # the σ of EstimatorParams are per sample at 1 kHz


def _model_and_feet(robot, feet):
    """(Pinocchio model with a free-flyer root, feet, foot radius or None) from a RobotConfig,
    a bundled config name, or a pinocchio.Model (then ``feet`` is required)."""
    if isinstance(robot, pin.Model):
        if feet is None:
            raise ValueError("feet (foot frame names) are required with a pinocchio.Model")
        return robot, tuple(feet), None
    from ..robots import RobotConfig, load_config

    config = load_config(robot) if isinstance(robot, str) else robot
    if not isinstance(config, RobotConfig):
        raise TypeError(f"robot must be a RobotConfig, a config name or a pinocchio.Model, got {type(robot).__name__}")
    model = pin.buildModelFromXML(config.urdf_text(), pin.JointModelFreeFlyer())
    return model, tuple(feet) if feet is not None else tuple(config.foot_frames), float(config.foot_radius)


class BaseEstimator:
    """Estimate of the floating base (and contacts) from IMU + encoders + joint torques.

    Args:
        robot: a :class:`wbid.robots.RobotConfig`, a bundled config name (e.g. "hyq"), or a
            ``pinocchio.Model`` with a free-flyer root (then pass ``feet``).
        dt: sample period (s).
        params: :class:`EstimatorParams` (default: the default sensors' values; with a config,
            ``foot_radius`` 0 is replaced by the config's foot radius).
        feet: foot frame names (default: the config's ``foot_frames``).

    Usage::

        est = BaseEstimator("hyq", sim.timestep)
        est.reset(q0, v0)                      # odometry frame = the frame of q0
        q_est, v_est = est.update(sensors.read(), planned_stance)

    Attributes after :meth:`update`: ``contacts`` {foot: bool}, ``foot_forces`` (n, 3, world
    axes), ``covariance`` (copy; order in :attr:`state_slices`), ``gyro_bias``, ``accel_bias``,
    ``feet_world`` (n, 3).
    """

    def __init__(self, robot, dt: float, params: Optional[EstimatorParams] = None, feet=None):
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        model, self.feet, radius = _model_and_feet(robot, feet)
        params = params if params is not None else EstimatorParams()
        if params.foot_radius == 0.0 and radius is not None:
            import dataclasses

            params = dataclasses.replace(params, foot_radius=radius)
        self.params = params
        self.dt = float(dt)
        self.model = model
        self.kin = LegKinematics(model, self.feet)
        self.n = len(self.feet)
        self.mass = float(pin.computeTotalMass(model))
        self.contact_estimator = ContactEstimator(self.feet, self.mass * 9.81 / self.n, params.contact)
        p = params
        scale = _REFERENCE_DT  # σ per 1 kHz sample -> density²: σ² · 1 ms
        self.ekf = BaseEKF(self.n, dict(
            gyro=p.gyro_sigma ** 2 * scale, accel=p.accel_sigma ** 2 * scale,
            gyro_bias=p.gyro_bias_walk ** 2, accel_bias=p.accel_bias_walk ** 2,
            foot_stance=p.foot_walk ** 2, foot_swing=p.swing_foot_walk ** 2,
        ))
        self._contact = np.ones(self.n, dtype=bool)
        self.foot_forces = np.zeros((self.n, 3))
        self.residuals = np.zeros((0, 3))
        self._nq = model.nq
        self._q = pin.neutral(model)
        self._v = np.zeros(model.nv)
        self._initialised = False

    # ------------------------------------------------------------------ setup
    @property
    def state_slices(self) -> dict[str, slice]:
        """Blocks of :attr:`covariance`: p, v, theta (local attitude), foot_<name>, accel_bias,
        gyro_bias."""
        e = self.ekf
        out = {"p": e.i_p, "v": e.i_v, "theta": e.i_th}
        out.update({f"foot_{f}": e.i_d(i) for i, f in enumerate(self.feet)})
        out.update(accel_bias=e.i_ba, gyro_bias=e.i_bg)
        return out

    def reset(self, q: np.ndarray, v: Optional[np.ndarray] = None, contacts=None) -> None:
        """Start from the state (q, v) (Pinocchio conventions; v default 0), biases 0 with their
        prior, feet where the kinematics put them. ``contacts``: initial contact states
        (default: all feet in contact, a standing start)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self._nq,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must be a finite vector of size {self._nq}")
        v = np.zeros(self.model.nv) if v is None else np.asarray(v, dtype=float)
        if v.shape != (self.model.nv,) or not np.all(np.isfinite(v)):
            raise ValueError(f"v must be a finite vector of size {self.model.nv}")
        e, p = self.ekf, self.params
        quat = q[3:7] / np.linalg.norm(q[3:7])
        e.R = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
        e.p = q[0:3].copy()
        e.v = e.R @ v[0:3]
        e.ba = np.zeros(3)
        e.bg = np.zeros(3)
        P = np.zeros((e.dim, e.dim))
        for sl, sig in ((e.i_p, p.init_position_sigma), (e.i_v, p.init_velocity_sigma),
                        (e.i_th, p.init_attitude_sigma), (e.i_ba, p.accel_bias_sigma0),
                        (e.i_bg, p.gyro_bias_sigma0)):
            P[sl, sl] = np.eye(3) * max(sig, 1e-9) ** 2
        e.P = P
        self.kin.update(q[7:])
        for i in range(self.n):
            e.anchor_foot(i, self.kin.positions[i].copy(), self._foot_cov(i))
        self._contact = np.ones(self.n, dtype=bool) if contacts is None else np.array(
            [bool(contacts[f]) for f in self.feet] if isinstance(contacts, dict) else contacts, dtype=bool)
        self.contact_estimator.reset(self._contact)
        self._q = q.copy()
        self._q[3:7] = quat
        self._v = v.copy()
        self._omega = self._v[3:6].copy()  # the low-passed angular velocity (controller output)
        self._initialised = True

    def _foot_cov(self, i: int) -> np.ndarray:
        """Covariance of foot i's kinematic position (last kinematics)."""
        return self.kin.position_covariances(self.params.encoder_sigma, self.params.kinematics_sigma)[i]

    # ------------------------------------------------------------------ per tick
    def update(self, reading, planned_stance: StanceLike) -> tuple[np.ndarray, np.ndarray]:
        """One estimator tick with a sensor sample; returns (q_est, v_est) (copies, Pinocchio
        conventions, as :meth:`wbid.sim.MujocoSim.state`). ``planned_stance``: {foot: bool} or
        the set of feet the gait has in stance. Raises ValueError on a non-finite sample (the
        state is then left unchanged)."""
        if not self._initialised:
            raise RuntimeError("BaseEstimator.update before reset(q, v)")
        gyro, accel = np.asarray(reading.gyro, float), np.asarray(reading.accel, float)
        qj, dqj, tau = (np.asarray(x, float) for x in (reading.q_joints, reading.dq_joints, reading.tau))
        if not np.isfinite(np.concatenate((gyro, accel, qj, dqj, tau))).all():
            raise ValueError(f"sensor reading is not finite: {reading}")
        e, dt = self.ekf, self.dt
        e.predict(gyro, accel, dt, self._contact)

        kin = self.kin
        kin.update(qj, tau, e.R.T @ GRAVITY)
        self.foot_forces = kin.forces @ e.R.T  # world axes
        previous = self._contact
        contact = self.contact_estimator.update(self.foot_forces[:, 2], planned_stance)
        self._contact = contact

        omega = gyro - e.bg
        held = contact & previous  # feet standing since the last tick: measurements
        r = self.params.foot_radius
        if r > 0.0 and held.any():  # rolling spherical feet: the centre moves by ω_f × (r ẑ) dt
            w = kin.foot_angular_velocity(omega, dqj) @ e.R.T  # world
            e.move_feet((r * dt) * np.stack((w[:, 1], -w[:, 0], np.zeros(self.n)), axis=1), held)
        cov = kin.position_covariances(self.params.encoder_sigma, self.params.kinematics_sigma)
        for i in np.flatnonzero(contact & ~previous):  # touchdown: anchor, no information yet
            e.anchor_foot(i, kin.positions[i], cov[i])
        idx = np.flatnonzero(held)
        self.residuals = e.update_feet(idx, kin.positions[idx], cov[idx])
        return self._output(qj, dqj, omega)

    def _output(self, qj, dqj, omega):
        e = self.ekf
        q = self._q
        q[0:3] = e.p
        q[3:7] = pin.Quaternion(e.R).coeffs()  # x, y, z, w
        q[7:] = qj
        v = self._v
        v[0:3] = e.R.T @ e.v
        fc = self.params.angular_velocity_cutoff_hz
        if fc > 0.0:  # first-order low-pass: the gyro's white noise would reach every frame velocity
            a = self.dt / (self.dt + 1.0 / (2.0 * np.pi * fc))
            self._omega += a * (omega - self._omega)
        else:
            self._omega = omega.copy()
        v[3:6] = self._omega
        v[6:] = dqj
        return q.copy(), v.copy()

    # ------------------------------------------------------------------ read-outs
    @property
    def contacts(self) -> dict[str, bool]:
        return {f: bool(c) for f, c in zip(self.feet, self._contact)}

    @property
    def covariance(self) -> np.ndarray:
        return self.ekf.P.copy()

    @property
    def gyro_bias(self) -> np.ndarray:
        return self.ekf.bg.copy()

    @property
    def accel_bias(self) -> np.ndarray:
        return self.ekf.ba.copy()

    @property
    def feet_world(self) -> np.ndarray:
        return self.ekf.d.copy()

    def std(self) -> dict[str, np.ndarray]:
        """Standard deviation of each state block (sqrt of the covariance diagonal)."""
        sd = np.sqrt(np.maximum(np.diag(self.ekf.P), 0.0))
        return {k: sd[s] for k, s in self.state_slices.items()}
