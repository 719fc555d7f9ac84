"""WalkMetrics (streaming walk figures) and WalkLog (bounded logs) on constructed signals with
closed-form answers."""

from __future__ import annotations

import numpy as np
import pytest

from wbid.walk_log import WalkLog, log_every, walk_log_shapes
from wbid.walk_metrics import VelocityError, WalkMetrics

R, DT = 0.02, 1e-3


def tick(m, t, feet, omega=None, contact=(True,), stance=(True,), tau=(0.0,), com=(0, 0, 0),
         com_ref=(0, 0, 0), forces=((0.0, 0.0, 100.0),)):
    m.update(t=t, com=np.array(com, float), com_ref=np.array(com_ref, float), base_pos=np.array([t, 0, 0.5]),
             base_rpy=np.zeros(3), feet=np.array(feet, float), foot_omega=np.zeros((1, 3)) if omega is None else omega,
             swing_refs=np.full((1, 3), np.nan), stance=np.array(stance), load=np.ones(1),
             contact=np.array(contact), forces=np.array(forces, float), ctrl_forces=np.array(forces, float),
             tau=np.array(tau, float), qp_ok=True, step_time=10.0)


def metrics():
    return WalkMetrics(1, np.array([10.0]), R, DT, weight=1000.0, torque_saturation=0.99, capacity=100)


def test_sliding_foot_slips_and_a_rolling_one_does_not():
    slide, roll = metrics(), metrics()
    w = 2.0  # rad/s about y: a sphere of radius R rolling along +x at v = w R
    for i in range(11):
        tick(slide, i * DT, [[1e-3 * i, 0, 0]])
        tick(roll, i * DT, [[w * R * DT * i, 0, 0]], omega=np.array([[0.0, w, 0.0]]))
    assert slide.summary()["foot_slip_max"] == pytest.approx(0.01)
    assert slide.summary()["contact_slip_max"] == pytest.approx(0.01)
    assert roll.summary()["foot_slip_max"] == pytest.approx(w * R * DT * 10)
    assert roll.summary()["contact_slip_max"] == pytest.approx(0.0, abs=1e-12)


def test_slip_restarts_with_each_stance():
    m = metrics()
    for i in range(5):
        tick(m, i * DT, [[1e-3 * i, 0, 0]])
    tick(m, 5 * DT, [[0.1, 0, 0]], contact=(False,))  # lift-off: the anchor is dropped
    for i in range(3):
        tick(m, (6 + i) * DT, [[0.2 + 1e-3 * i, 0, 0]])
    assert m.summary()["foot_slip_max"] == pytest.approx(0.004)


def test_errors_torques_and_friction():
    m = metrics()
    tick(m, 0.0, [[0, 0, 0]], com=(0.003, 0.004, 0), tau=(2.0,), forces=((30.0, 40.0, 100.0),))
    tick(m, DT, [[0, 0, 0]], com=(0.0, 0.0, 0), tau=(9.95,), forces=((0.0, 0.0, 10.0),))  # f_n < 5 % of 1000 N
    s = m.summary()
    assert s["com_err_xy_max"] == pytest.approx(0.005)
    assert s["com_err_xy_rms"] == pytest.approx(np.sqrt(0.005**2 / 2))
    assert s["torque_jump_max"] == pytest.approx(7.95)
    assert s["tau_ratio_max"] == pytest.approx(0.995)
    assert s["tau_saturated_fraction"] == pytest.approx(0.5)
    assert s["friction_used_max"] == pytest.approx(0.5)  # the light foot is not counted


def test_log_is_bounded_and_decimated():
    assert log_every(1000, 50_000) == 1 and log_every(350_000, 50_000) == 7
    n = 350_000  # a 10 m crawl at 1 kHz
    log = WalkLog(n, walk_log_shapes(4, 12), log_every(n))
    size = sum(a.nbytes for a in log._data.values())
    assert size <= 100e6, size
    for k in range(n):
        if log.due(k):
            log.record(t=k * 1e-3)
    t = log.arrays()["t"]
    assert len(t) == 50_000 and t[1] - t[0] == pytest.approx(7e-3)


def test_velocity_error_averages_a_stride_and_counts_the_cruise_only():
    """A velocity oscillating about the command within each period is tracked (error ≈ 0); a
    constant 5 cm/s lag is 5 % of 1 m/s; ticks below the cruise speed do not count."""
    period, dt = 0.3, 1e-3
    wobble, lag = VelocityError(period, dt, 1.0), VelocityError(period, dt, 1.0)
    for k in range(3000):
        t = k * dt
        ref = np.array([min(1.0, t), 0.0, 0.0])  # a ramp, then the cruise
        wobble.update(ref + [0.2 * np.sin(2 * np.pi * t / period), 0.1 * np.cos(2 * np.pi * t / period), 0], ref)
        lag.update(ref - [0.05, 0.0, 0.0], ref)
    w, g = wobble.summary(), lag.summary()
    assert w["velocity_err_rms"] < 1e-3 and w["velocity_err_instant_rms"] == pytest.approx(np.sqrt(0.2**2 / 2 + 0.1**2 / 2), rel=0.01)
    assert g["velocity_err_fraction"] == pytest.approx(0.05) and g["velocity_err_max"] == pytest.approx(0.05)
    assert VelocityError(period, dt, 0.0).summary()["velocity_err_rms"] is None  # no cruise: not measured
