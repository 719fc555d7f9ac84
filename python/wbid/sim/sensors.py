"""Simulated robot sensors read from MuJoCo after each step: IMU, joint encoders, joint torques.

What a real quadruped gives its estimator instead of the simulator's true base state:

* **IMU** on the base (the root body's frame, i.e. Pinocchio's ``root_joint`` frame, axes
  aligned with it):
  - gyro: angular velocity of the base in the IMU frame (rad/s);
  - accelerometer: specific force ``Rᵀ (a - g)`` in the IMU frame (m/s²), what a real
    accelerometer measures: ``+9.81`` along the world's up axis at rest, 0 in free fall.
* **Joint encoders**: positions (rad), and velocities "as a driver gives them": by default the
  backward difference of the *measured* positions through a first-order low-pass
  (``velocity_cutoff_hz``), or (``encoder_velocity="noisy"``) the true rate plus white noise.
* **Joint torques**: the torques the actuators applied during the step (MuJoCo's
  ``actuator_force``: the command after the effort clamp), with noise.

Timing. ``read()`` after ``sim.step`` describes the step just taken, like the delta-angle /
delta-velocity output of an IMU: the gyro is the angular velocity MuJoCo's semi-implicit Euler
integrated the orientation with (the post-step one), the accelerometer the specific force over
the step (``mj_rnePostConstraint`` at the pre-step state, the acceleration MuJoCo integrated),
expressed in the IMU frame at the start of the step; encoders read the post-step joints, torque
sensors the torques applied during the step. With these, ``R ← R Exp(ω dt)``,
``v ← v + dt (R f + g)``, ``p ← p + dt v`` reproduces MuJoCo's base motion (up to the implicit
joint-damping correction of ``implicitfast``, ≈ 0.1 % of the acceleration).

Noise model (per channel, :class:`NoiseModel`): white noise ``sigma`` per sample at 1 kHz (for
another timestep it is scaled by ``sqrt(1 ms / dt)``: the same noise density), plus a bias
``b0 + random walk``: ``b0 ~ N(0, bias_sigma²)`` drawn once per :class:`Sensors`, and
``b_{k+1} = b_k + bias_walk · sqrt(dt) · N(0, 1)``. Everything is drawn from one
``numpy.random.Generator(seed)``: the same seed gives the same readings.

Default values (:class:`SensorParams`), a consumer MEMS IMU and good joint encoders:

* gyro σ 0.01 rad/s per 1 kHz sample = 3.2e-4 rad/s/√Hz (0.018 °/s/√Hz; Bosch BMI088 data
  sheet: 0.014 °/s/√Hz, TDK ICM-20948: 0.015 °/s/√Hz); initial bias σ 0.01 rad/s (0.57 °/s; the
  BMI088's zero-rate offset is specified ±1 °/s); bias walk 1e-4 rad/s/√s (≈ 5× the
  ADIS16448's 1.9e-5 used by the EuRoC data set, a tactical-grade unit).
* accelerometer σ 0.1 m/s² per sample = 3.2e-3 m/s²/√Hz (320 µg/√Hz; BMI088: 175 µg/√Hz,
  ICM-20948: 230 µg/√Hz); initial bias σ 0.1 m/s² (10 mg; BMI088 zero-g offset ±20 mg); bias
  walk 3e-3 m/s²/√s (the EuRoC ADIS16448 value).
* encoders σ 1e-4 rad (a 16-bit absolute encoder has a 9.6e-5 rad step), no bias; velocity:
  difference of the measured positions, low-passed at 200 Hz.
* joint torques σ 0.2 N m white (HyQ-class torque / load-cell sensing), no bias.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import mujoco
import numpy as np

__all__ = ["NoiseModel", "SensorParams", "SensorReading", "Sensors", "GRAVITY_WORLD"]

GRAVITY_WORLD = np.array([0.0, 0.0, -9.81])
_REFERENCE_DT = 1e-3  # sigma values are per sample at this rate


@dataclasses.dataclass(frozen=True)
class NoiseModel:
    """Noise of one sensor channel (same units as the channel).

    sigma: white noise standard deviation per 1 kHz sample; bias_sigma: standard deviation of
    the initial (constant) bias; bias_walk: random-walk density of the bias (units/√s)."""

    sigma: float = 0.0
    bias_sigma: float = 0.0
    bias_walk: float = 0.0

    def __post_init__(self):
        for name in ("sigma", "bias_sigma", "bias_walk"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"NoiseModel.{name} must be a finite number >= 0, got {value!r}")

    def scaled(self, factor: float) -> "NoiseModel":
        return NoiseModel(self.sigma * factor, self.bias_sigma * factor, self.bias_walk * factor)


@dataclasses.dataclass(frozen=True)
class SensorParams:
    """Noise of every simulated sensor (defaults: the module docstring says where they come from).

    encoder_velocity: "difference" (backward difference of the measured positions, low-passed at
    ``velocity_cutoff_hz``; None or 0 = no filter) or "noisy" (true rate + ``joint_velocity``
    noise)."""

    gyro: NoiseModel = NoiseModel(0.01, 0.01, 1e-4)
    accel: NoiseModel = NoiseModel(0.1, 0.1, 3e-3)
    encoder: NoiseModel = NoiseModel(1e-4, 0.0, 0.0)
    joint_velocity: NoiseModel = NoiseModel(0.01, 0.0, 0.0)
    torque: NoiseModel = NoiseModel(0.2, 0.0, 0.0)
    encoder_velocity: str = "difference"
    velocity_cutoff_hz: Optional[float] = 200.0

    def __post_init__(self):
        if self.encoder_velocity not in ("difference", "noisy"):
            raise ValueError(f"encoder_velocity must be 'difference' or 'noisy', got {self.encoder_velocity!r}")
        fc = self.velocity_cutoff_hz
        if fc is not None and not (math.isfinite(fc) and fc >= 0.0):
            raise ValueError(f"velocity_cutoff_hz must be None or a finite number >= 0, got {fc!r}")

    def scaled(self, factor: float) -> "SensorParams":
        """The same sensors with every noise, bias and bias walk multiplied by ``factor``
        (0: perfect sensors, up to the velocity filter and differencing; for fault campaigns)."""
        if not (math.isfinite(factor) and factor >= 0.0):
            raise ValueError(f"factor must be a finite number >= 0, got {factor!r}")
        return dataclasses.replace(
            self, gyro=self.gyro.scaled(factor), accel=self.accel.scaled(factor),
            encoder=self.encoder.scaled(factor), joint_velocity=self.joint_velocity.scaled(factor),
            torque=self.torque.scaled(factor),
        )

    @classmethod
    def perfect(cls) -> "SensorParams":
        """Noise-free sensors; joint velocities are the true rates."""
        return cls(encoder_velocity="noisy").scaled(0.0)


@dataclasses.dataclass
class SensorReading:
    """One sample of every sensor (Pinocchio joint order, i.e. the order of ``v[6:]``).

    t: simulator time of the sample (s, after the step); gyro (3,), accel (3,): IMU frame;
    q_joints, dq_joints, tau: (n_joints,)."""

    t: float
    gyro: np.ndarray
    accel: np.ndarray
    q_joints: np.ndarray
    dq_joints: np.ndarray
    tau: np.ndarray


class _Channel:
    """White noise + bias random walk of one vector channel."""

    def __init__(self, noise: NoiseModel, size: int, dt: float, rng: np.random.Generator):
        self.rng = rng
        self.size = size
        self.sigma = noise.sigma * math.sqrt(_REFERENCE_DT / dt)
        self.walk = noise.bias_walk * math.sqrt(dt)
        self.bias = rng.normal(0.0, noise.bias_sigma, size) if noise.bias_sigma > 0 else np.zeros(size)

    def corrupt(self, value: np.ndarray) -> np.ndarray:
        out = value + self.bias
        if self.sigma > 0:
            out = out + self.rng.normal(0.0, self.sigma, self.size)
        if self.walk > 0:
            self.bias = self.bias + self.rng.normal(0.0, self.walk, self.size)
        return out


class Sensors:
    """Simulated sensors of a :class:`~wbid.sim.MujocoSim`; call :meth:`read` once after every
    ``sim.step`` (the encoder velocity differentiates successive reads).

    Args:
        sim: the simulator (its MjData is read, never written except ``cacc``/``cfrc_*`` by
            ``mj_rnePostConstraint``, which the step does not use).
        params: noise (default :class:`SensorParams`).
        seed: seed of the ``numpy.random.Generator`` of all noises and biases.

    Attributes: ``gyro_bias``, ``accel_bias`` (the current true biases, for tests and logs).
    """

    def __init__(self, sim, params: Optional[SensorParams] = None, seed: int = 0):
        self.sim = sim
        self.params = params if params is not None else SensorParams()
        self.dt = sim.timestep
        self.rng = np.random.default_rng(seed)
        n = sim.joint_map.n_joints
        p = self.params
        self._gyro = _Channel(p.gyro, 3, self.dt, self.rng)
        self._accel = _Channel(p.accel, 3, self.dt, self.rng)
        self._encoder = _Channel(p.encoder, n, self.dt, self.rng)
        self._velocity = _Channel(p.joint_velocity, n, self.dt, self.rng)
        self._torque = _Channel(p.torque, n, self.dt, self.rng)
        fc = p.velocity_cutoff_hz
        # first-order low-pass y += alpha (x - y), alpha = dt / (dt + 1 / (2 pi fc))
        self._alpha = 1.0 if not fc else self.dt / (self.dt + 1.0 / (2.0 * math.pi * fc))
        self._acc6 = np.zeros(6)
        self._q_prev: Optional[np.ndarray] = None
        self._dq_filtered: Optional[np.ndarray] = None
        jm = sim.joint_map
        self._qpos_index, self._qvel_index = jm.qpos_index, jm.qvel_index
        self._act_index = jm.ctrl_index
        if np.any(self._act_index < 0):
            raise ValueError("every joint needs an actuator for the torque sensors")

    @property
    def gyro_bias(self) -> np.ndarray:
        return self._gyro.bias.copy()

    @property
    def accel_bias(self) -> np.ndarray:
        return self._accel.bias.copy()

    def true_specific_force(self) -> np.ndarray:
        """Noise-free accelerometer: ``Rᵀ (a - g)`` of the base over the last step, IMU frame."""
        m, d = self.sim.model, self.sim.data
        # cacc includes -g (MuJoCo starts the recursion at the world with -gravity), and
        # mj_objectAcceleration adds the ω × v term: the classical acceleration of the frame
        # origin, in the body frame at the state the step started from.
        mujoco.mj_rnePostConstraint(m, d)
        mujoco.mj_objectAcceleration(m, d, mujoco.mjtObj.mjOBJ_XBODY, self.sim.base_body, self._acc6, 1)
        return self._acc6[3:].copy()

    def true_angular_velocity(self) -> np.ndarray:
        """Noise-free gyro: the base angular velocity (body frame) after the step."""
        b = self.sim.joint_map.base_qvel
        return np.array(self.sim.data.qvel[b + 3:b + 6])

    def read(self) -> SensorReading:
        """Sample every sensor (see the module docstring for what and when)."""
        d = self.sim.data
        gyro = self._gyro.corrupt(self.true_angular_velocity())
        accel = self._accel.corrupt(self.true_specific_force())
        q = self._encoder.corrupt(np.array(d.qpos[self._qpos_index]))
        if self.params.encoder_velocity == "noisy":
            dq = self._velocity.corrupt(np.array(d.qvel[self._qvel_index]))
        else:
            dq = self._differentiate(q)
        tau = self._torque.corrupt(np.array(d.actuator_force[self._act_index]))
        return SensorReading(float(d.time), gyro, accel, q, dq, tau)

    def _differentiate(self, q: np.ndarray) -> np.ndarray:
        if self._q_prev is None:  # first read: start from the true rates (a driver's warm-up)
            self._dq_filtered = np.array(self.sim.data.qvel[self._qvel_index])
        else:
            raw = (q - self._q_prev) / self.dt
            self._dq_filtered = self._dq_filtered + self._alpha * (raw - self._dq_filtered)
        self._q_prev = q
        return self._dq_filtered.copy()
