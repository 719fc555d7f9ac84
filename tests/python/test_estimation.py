"""Simulated sensors (wbid.sim.sensors) and the base estimator (wbid.estimation).

References: closed forms (an accelerometer at rest reads Rᵀ(−g), in free fall 0; a gyro reads
the body angular velocity; a pure rotation integrates to R0 Exp(ω t)), MuJoCo's own integration
(finite differences of its velocities), and, along a short HyQ crawl driven on the true state,
the simulator's truth (``sim.state()``, ``sim.foot_contacts()``; the estimator never sees them).
"""

from __future__ import annotations

import types

import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import standing_feedforward

from wbid.estimation import BaseEstimator, ContactParams, EstimatedState, EstimatorParams
from wbid.estimation.evaluate import open_loop_recorder
from wbid.robots import load_config, reference_configuration
from wbid.sim import MujocoSim
from wbid.sim.sensors import NoiseModel, SensorParams, SensorReading, Sensors

G = np.array([0.0, 0.0, -9.81])


def _rot(q):
    return pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()


@pytest.fixture(scope="module")
def sim():
    return MujocoSim("hyq")


# ---------------------------------------------------------------------------- sensors
def test_accelerometer_free_fall_reads_zero(sim):
    q = reference_configuration(sim.config, sim.pin_model)
    q[2] = 5.0
    q[3:7] = pin.Quaternion(pin.exp3(np.array([0.4, -0.3, 0.8]))).coeffs()
    sim.reset(q)
    sensors = Sensors(sim, SensorParams.perfect())
    for _ in range(5):
        sim.step(np.zeros(12))
        r = sensors.read()
        assert np.abs(r.accel).max() < 1e-9
        assert np.abs(r.gyro).max() < 1e-9


def test_accelerometer_at_rest_reads_minus_g_rotated(sim):
    q = reference_configuration(sim.config, sim.pin_model)
    sim.reset(q)
    tau, _ = standing_feedforward(sim.pin_model, q, sim.config.foot_frames)
    sensors = Sensors(sim, SensorParams.perfect())
    for _ in range(1500):  # settle on the feet: gravity feed-forward + stiff joint PD
        qk, vk = sim.state()
        sim.step(tau + 800.0 * (q[7:] - qk[7:]) - 40.0 * vk[6:])
    qk, vk = sim.state()
    sim.step(tau + 800.0 * (q[7:] - qk[7:]) - 40.0 * vk[6:])
    r = sensors.read()
    assert np.linalg.norm(sim.state()[1]) < 1e-3
    R = sim.data.xmat[sim.base_body].reshape(3, 3)  # the pre-step attitude the sample uses
    assert np.linalg.norm(r.accel - R.T @ -G) < 0.02  # the robot is still, not perfectly at rest
    assert abs(np.linalg.norm(r.accel) - 9.81) < 0.02


def test_accelerometer_matches_mujoco_integration_in_motion(sim):
    """f = R_kᵀ((v_{k+1} − v_k)/dt − g): MuJoCo's velocity increment, spinning in the air and
    after landing (the implicit joint damping makes them differ by ≈ 0.1 %)."""
    rng = np.random.default_rng(4)
    q = reference_configuration(sim.config, sim.pin_model)
    q[2] = 0.75
    v = np.zeros(sim.pin_model.nv)
    v[:6] = rng.normal(0.0, 1.0, 6)
    v[6:] = rng.normal(0.0, 2.0, 12)
    sim.reset(q, v)
    sensors = Sensors(sim, SensorParams.perfect())
    worst = 0.0
    for k in range(400):
        v0 = sim.data.qvel[:3].copy()
        R0 = sim.data.xmat[sim.base_body].reshape(3, 3).copy()
        sim.step(rng.normal(0.0, 20.0, 12))
        f_ref = R0.T @ ((sim.data.qvel[:3] - v0) / sim.timestep - G)
        r = sensors.read()
        worst = max(worst, np.linalg.norm(r.accel - f_ref) / (0.05 + 0.01 * np.linalg.norm(f_ref)))
        np.testing.assert_allclose(r.gyro, sim.state()[1][3:6], atol=1e-12)
    assert worst < 1.0


def test_sensor_noise_statistics_and_determinism(sim):
    sim.reset(reference_configuration(sim.config, sim.pin_model))
    params = SensorParams(gyro=NoiseModel(0.01), accel=NoiseModel(0.1), encoder=NoiseModel(1e-4),
                          torque=NoiseModel(0.2), encoder_velocity="noisy")
    a, b, c = Sensors(sim, params, seed=7), Sensors(sim, params, seed=7), Sensors(sim, params, seed=8)
    perfect = Sensors(sim, SensorParams.perfect())
    ra, rb, rc = [a.read() for _ in range(2000)], [b.read() for _ in range(2000)], c.read()
    truth = perfect.read()  # the state does not change between reads
    np.testing.assert_array_equal(ra[5].gyro, rb[5].gyro)
    assert not np.allclose(ra[0].gyro, rc.gyro)
    for name, sigma in (("gyro", 0.01), ("accel", 0.1), ("q_joints", 1e-4), ("tau", 0.2)):
        err = np.array([getattr(r, name) - getattr(truth, name) for r in ra])
        assert abs(err.mean()) < 0.1 * sigma
        assert abs(err.std() / sigma - 1.0) < 0.05, name


def test_imu_bias_and_scaling(sim):
    sim.reset(reference_configuration(sim.config, sim.pin_model))
    params = SensorParams()
    s = Sensors(sim, params, seed=1)
    b0 = s.gyro_bias
    for _ in range(1000):
        s.read()
    assert 0 < np.linalg.norm(s.gyro_bias - b0) < 10 * 1e-4 * np.sqrt(3.0)  # 1 s of random walk
    assert np.linalg.norm(b0) > 0
    z = params.scaled(0.0)
    assert z.gyro.sigma == z.accel.bias_sigma == z.gyro.bias_walk == 0.0
    assert params.scaled(2.0).accel.sigma == pytest.approx(0.2)
    with pytest.raises(ValueError):
        NoiseModel(sigma=-1.0)
    with pytest.raises(ValueError):
        params.scaled(float("nan"))
    with pytest.raises(ValueError):
        SensorParams(encoder_velocity="guess")


# ---------------------------------------------------------------------------- estimator, synthetic
def _reading(gyro, accel, qj, tau):
    return SensorReading(0.0, np.asarray(gyro, float), np.asarray(accel, float), qj.copy(),
                         np.zeros_like(qj), np.asarray(tau, float))


def test_pure_rotation_integrates_to_closed_form():
    est = BaseEstimator("hyq", 1e-3, EstimatorParams(contact=ContactParams(swing_on=1e3, swing_off=1e3)))
    q = reference_configuration(load_config("hyq"), est.model)
    q[3:7] = pin.Quaternion(pin.exp3(np.array([0.1, 0.2, -0.3]))).coeffs()
    R0 = _rot(q)
    est.reset(q, contacts=[False] * 4)
    w = np.array([0.3, -0.5, 0.7])
    R = R0
    for k in range(500):  # at the base origin: a = 0, f = Rᵀ(0 − g) in the pre-step frame
        qe, ve = est.update(_reading(w, R.T @ -G, q[7:], np.zeros(12)), [])
        R = R @ pin.exp3(w * 1e-3)
    np.testing.assert_allclose(_rot(qe), R0 @ pin.exp3(w * 0.5), atol=1e-9)
    np.testing.assert_allclose(ve[:6], np.r_[0, 0, 0, w], atol=1e-9)
    np.testing.assert_allclose(qe[:3], q[:3], atol=1e-9)
    assert not any(est.contacts.values())


def test_standing_estimates_gyro_bias_and_keeps_still():
    """Static robot, biased IMU, feet standing: the gyro bias (all 3 axes) is observable from the
    fixed feet, the velocity stays 0, the attitude does not drift with the bias."""
    est = BaseEstimator("hyq", 1e-3)
    est_cfg = load_config("hyq")
    q = reference_configuration(est_cfg, est.model)
    tau, _ = standing_feedforward(est.model, q, est_cfg.foot_frames)
    est.reset(q)
    bg, ba = np.array([0.01, -0.008, 0.012]), np.array([0.05, -0.05, 0.08])
    R = _rot(q)
    for _ in range(2000):
        qe, ve = est.update(_reading(bg, R.T @ -G + ba, q[7:], tau), est_cfg.foot_frames)
    np.testing.assert_allclose(est.gyro_bias, bg, atol=5e-4)
    assert abs(est.accel_bias[2] - ba[2]) < 5e-3  # vertical: observable at rest
    assert np.linalg.norm(ve[:6]) < 1e-3
    assert np.linalg.norm(pin.log3(R.T @ _rot(qe))) < 2e-3
    assert all(est.contacts.values())
    sd = est.std()
    assert sd["gyro_bias"].max() < 2e-3 and np.all(np.isfinite(est.covariance))


def test_angular_velocity_output_is_low_passed():
    """White gyro noise σ through the first-order output filter (α = dt / (dt + 1/(2π f_c))):
    its σ becomes σ √(α / (2 − α)) (closed form of the filter's stationary variance); f_c = 0
    hands the raw gyro on."""
    est_cfg = load_config("hyq")
    rng = np.random.default_rng(0)
    sigma, out = 0.01, {}
    for fc in (50.0, 0.0):
        est = BaseEstimator("hyq", 1e-3, EstimatorParams(angular_velocity_cutoff_hz=fc))
        q = reference_configuration(est_cfg, est.model)
        tau, _ = standing_feedforward(est.model, q, est_cfg.foot_frames)
        est.reset(q)
        R = _rot(q)
        w = []
        for k in range(1200):  # the filter's time constant is 3 ticks: stationary after 200
            _, ve = est.update(_reading(sigma * rng.standard_normal(3), R.T @ -G, q[7:], tau), est_cfg.foot_frames)
            if k >= 200:
                w.append(ve[3:6])
        out[fc] = np.std(np.array(w), axis=0).mean()
    a = 1e-3 / (1e-3 + 1.0 / (2 * np.pi * 50.0))
    assert out[50.0] == pytest.approx(sigma * np.sqrt(a / (2 - a)), rel=0.15)
    assert out[0.0] == pytest.approx(sigma, rel=0.1)


def test_estimator_bad_inputs():
    est = BaseEstimator("hyq", 1e-3)
    q = reference_configuration(load_config("hyq"), est.model)
    r = _reading(np.zeros(3), -G, q[7:], np.zeros(12))
    with pytest.raises(RuntimeError):
        est.update(r, [])
    est.reset(q)
    with pytest.raises(ValueError, match="unknown feet"):
        est.update(r, ["lf_fot"])
    bad = _reading([np.nan, 0, 0], -G, q[7:], np.zeros(12))
    with pytest.raises(ValueError, match="not finite"):
        est.update(bad, [])
    with pytest.raises(ValueError):
        est.reset(q[:-1])
    with pytest.raises(ValueError):
        BaseEstimator("hyq", 0.0)
    with pytest.raises(ValueError):
        EstimatorParams(gyro_sigma=0.0)


# ---------------------------------------------------------------------------- along a crawl
@pytest.fixture(scope="module")
def crawl(sim):
    """A 0.1 m HyQ crawl driven on the TRUE state, the estimator running beside it (open loop):
    per tick the estimate, the truth, the biases, the contacts and the estimator's wall time."""
    from wbid.walk import run_walk

    source = EstimatedState(sim, seed=3)
    callback, log = open_loop_recorder(sim, source)
    result = run_walk("hyq", distance=0.1, progress=False, sim=sim, callback=callback)
    assert not result.summary["fell"]
    return types.SimpleNamespace(**{k: np.array(v) for k, v in log.items()})


def test_crawl_velocity_error(crawl):
    err = crawl.v[:, :3] - crawl.vt[:, :3]
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    assert rms.max() < 4e-3, rms  # m/s, LOCAL axes (measured ≈ 1.6-2.1 mm/s)
    # tick to tick the estimate is as smooth as the truth (what the controller's D terms see)
    jump = np.sqrt(np.mean(np.diff(crawl.v[:, :3], axis=0) ** 2, axis=0))
    jump_true = np.sqrt(np.mean(np.diff(crawl.vt[:, :3], axis=0) ** 2, axis=0))
    assert np.all(jump < jump_true + 3e-4), (jump, jump_true)


def test_crawl_orientation_error(crawl):
    err = np.array([pin.log3(_rot(qt).T @ _rot(q)) for q, qt in zip(crawl.q, crawl.qt)])
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    assert rms[:2].max() < 3e-3, rms  # roll, pitch (rad; measured ≈ 1 mrad)
    assert np.abs(err[:, 2]).max() < 3e-3, rms  # yaw is unobservable but drifts slowly


def test_crawl_position_drift(crawl):
    travel = np.linalg.norm(crawl.qt[-1, :2] - crawl.qt[0, :2])
    assert travel > 0.08
    drift = np.linalg.norm(crawl.q[-1, :2] - crawl.qt[-1, :2])
    assert drift < 0.02 * travel, (drift, travel)  # measured ≈ 0.3 %
    assert abs(crawl.q[-1, 2] - crawl.qt[-1, 2]) < 5e-3


def test_crawl_gyro_bias_converges(crawl):
    err0 = np.linalg.norm(crawl.bgt[0])  # the estimate starts at 0
    err = np.linalg.norm(crawl.bg[-1] - crawl.bgt[-1])
    assert err < 1e-3 and err < 0.2 * err0, (err, err0)


def test_crawl_contacts_agree_with_mujoco(crawl):
    agree = np.mean(crawl.c == crawl.ct, axis=0)
    assert agree.min() > 0.9, agree  # they differ around touchdown / lift-off (force ramps)
    # an estimated contact is (nearly) always a real one: never a swinging foot taken as stance
    false_contact = np.mean(crawl.c & ~crawl.ct)
    assert false_contact < 0.01, false_contact


def test_crawl_estimator_cost(crawl):
    median_us = 1e6 * np.median(crawl.cost)
    print(f"sensors + estimator per tick: median {median_us:.0f} us")
    assert median_us < 5000  # generous: a shared, slow machine; docs/estimation.md has figures


def test_walk_on_the_estimate():
    """run_walk(estimator="ekf"): the controller reads only the EKF's state (2 s of crawl); the
    walk stands, and the estimate it ends with is within 5 mm of MuJoCo's true base position."""
    from wbid.walk import run_walk

    r = run_walk("hyq", distance=0.15, max_time=2.0, progress=False, estimator="ekf", seed=2)
    s = r.summary
    assert not s["fell"] and s["qp_failures"] == 0
    assert 0.0 < s["estimate_error_xy"] < 5e-3, s["estimate_error_xy"]
    assert s["com_err_xy_rms"] < 3e-3 and s["torque_jump_max"] < 10.0


def test_a_planned_lift_off_ends_the_contact_at_once():
    """A trot lifts a loaded foot without unloading it: the plan's stance → swing ends the
    contact even while the force estimate is still above swing_off; a planned-swing foot needs
    swing_on to come back."""
    from wbid.estimation.contact import ContactEstimator

    est = ContactEstimator(("a", "b"), 100.0, ContactParams(stance_on=0.1, stance_off=0.04, swing_on=0.3, swing_off=0.15))
    assert est.update(np.array([50.0, 50.0]), {"a": True, "b": True}).tolist() == [True, True]
    assert est.update(np.array([20.0, 50.0]), {"a": False, "b": True}).tolist() == [False, True]  # 20 N > swing_off
    assert est.update(np.array([20.0, 50.0]), {"a": False, "b": True}).tolist() == [False, True]  # < swing_on
    assert est.update(np.array([31.0, 50.0]), {"a": False, "b": True}).tolist() == [True, True]  # an early touchdown
