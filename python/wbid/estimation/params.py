"""Tuning of the base-state estimator (:class:`~wbid.estimation.BaseEstimator`).

The IMU and encoder values describe the sensors the filter expects (σ per 1 kHz sample, like
:class:`wbid.sim.sensors.SensorParams`; :meth:`EstimatorParams.from_sensors` copies them); the
others are model errors the filter must tolerate (feet that roll or creep, kinematic errors).
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ["EstimatorParams", "ContactParams"]


@dataclasses.dataclass(frozen=True)
class ContactParams:
    """Contact-state hysteresis on the estimated normal force, in fractions of the nominal
    per-foot load ``m g / n_feet``. A foot the planner has in stance turns on above
    ``stance_on`` and off below ``stance_off``; a foot the planner has in swing needs more
    (``swing_on`` / ``swing_off``): an early touchdown is accepted, swing-leg inertia is not
    taken for a contact."""

    stance_on: float = 0.10
    stance_off: float = 0.04
    swing_on: float = 0.30
    swing_off: float = 0.15

    def __post_init__(self):
        for name in ("stance_on", "stance_off", "swing_on", "swing_off"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"ContactParams.{name} must be a finite number >= 0, got {value!r}")
        if self.stance_off > self.stance_on or self.swing_off > self.swing_on:
            raise ValueError("ContactParams: an 'off' threshold must not exceed its 'on' threshold")


@dataclasses.dataclass(frozen=True)
class EstimatorParams:
    """Noise model of the filter (standard deviations).

    gyro_sigma, accel_sigma: white noise per 1 kHz sample (rad/s, m/s²);
    gyro_bias_walk, accel_bias_walk: bias random walks (per √s);
    gyro_bias_sigma0, accel_bias_sigma0: prior of the initial biases;
    encoder_sigma: joint position noise (rad), mapped through the leg Jacobian;
    kinematics_sigma: extra foot-position measurement noise (m): model errors, foot deformation;
    foot_walk: stance-foot position random walk (m/√s): creep, rolling the model misses;
    swing_foot_walk: random walk of a foot out of contact (m/√s; it is re-anchored at touchdown);
    init_position_sigma, init_velocity_sigma, init_attitude_sigma: prior at :meth:`reset`
    (m, m/s, rad); a small attitude σ trusts the initial roll/pitch, which then calibrates the
    horizontal accelerometer bias (otherwise indistinguishable from a tilt while the base does
    not rotate);
    foot_radius: radius of spherical feet (m): a stance foot's centre moves by ω_foot × r ẑ
    as the foot rolls (0: point feet);
    angular_velocity_cutoff_hz: first-order low-pass of the angular velocity handed to the
    controller (the filter itself uses the raw gyro; 0: raw). The gyro's white noise (0.01 rad/s
    per sample) reaches every frame velocity of the controller: unfiltered, HyQ's crawl has
    torque jumps of 8.7 N m tick to tick (3.4 N m on the true state, 4.9 with a noise-free gyro);
    at 50 Hz the noise is ≈ 0.4× and the lag 3 ms.
    """

    gyro_sigma: float = 0.01
    accel_sigma: float = 0.1
    gyro_bias_walk: float = 1e-4
    accel_bias_walk: float = 3e-3
    gyro_bias_sigma0: float = 0.01
    accel_bias_sigma0: float = 0.1
    encoder_sigma: float = 1e-4
    kinematics_sigma: float = 1e-3
    foot_walk: float = 2e-3
    swing_foot_walk: float = 1.0
    init_position_sigma: float = 1e-4
    init_velocity_sigma: float = 1e-3
    init_attitude_sigma: float = 1e-3
    foot_radius: float = 0.0
    angular_velocity_cutoff_hz: float = 50.0
    contact: ContactParams = ContactParams()

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name == "contact":
                continue
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"EstimatorParams.{f.name} must be a finite number >= 0, got {value!r}")
        for name in ("gyro_sigma", "accel_sigma", "kinematics_sigma", "foot_walk", "swing_foot_walk"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"EstimatorParams.{name} must be > 0 (the filter needs some noise)")

    @classmethod
    def from_sensors(cls, sensors, **overrides) -> "EstimatorParams":
        """Noise values of a :class:`wbid.sim.sensors.SensorParams` (a zero σ is raised to a
        small floor: the filter needs positive noise), then ``overrides``."""
        floor = lambda x, lo: max(float(x), lo)  # noqa: E731
        kw = dict(
            gyro_sigma=floor(sensors.gyro.sigma, 1e-4),
            accel_sigma=floor(sensors.accel.sigma, 1e-3),
            gyro_bias_walk=sensors.gyro.bias_walk,
            accel_bias_walk=sensors.accel.bias_walk,
            gyro_bias_sigma0=floor(sensors.gyro.bias_sigma, 1e-5),
            accel_bias_sigma0=floor(sensors.accel.bias_sigma, 1e-4),
            encoder_sigma=sensors.encoder.sigma,
        )
        kw.update(overrides)
        return cls(**kw)

    @classmethod
    def for_dynamic_gait(cls, sensors, **overrides) -> "EstimatorParams":
        """:meth:`from_sensors` with a dynamic gait's contact thresholds: a planned-swing foot is
        a contact only above 1.5 × its nominal load. A trot swings its legs hard: the quasi-static
        force estimate of a swinging Go2 foot in the air reached 0.84 × m g / 4 (in place, 95th
        percentile 0.55), where a crawl's stays under ``swing_on`` = 0.3."""
        overrides.setdefault("contact", ContactParams(swing_on=1.5, swing_off=1.0))
        return cls.from_sensors(sensors, **overrides)
