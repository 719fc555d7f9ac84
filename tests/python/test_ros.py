"""wbid on ROS 2: the pieces against closed forms (joint order, the commanded crawl, the initial
state, the markers), then the nodes over DDS on localhost: HyQ stands 5 s and crawls 0.3 m
commanded by a Twist (measured in the simulator), the sim's damping mode and refused commands,
the controller's stale-data path and clean shutdown."""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("mujoco")

from wbid.ros.joint_order import JointOrder  # noqa: E402

# ------------------------------------------------------------------ pieces (no DDS)


def test_joint_order_maps_by_name_and_refuses_a_wrong_set():
    order = JointOrder(["a", "b", "c"], ["c", "a", "b"])
    x = np.array([1.0, 2.0, 3.0])  # wbid order a, b, c
    np.testing.assert_array_equal(order.to_ros(x), [3.0, 1.0, 2.0])
    np.testing.assert_array_equal(order.to_model(order.to_ros(x)), x)
    pos, vel = order.from_joint_state(["x", "b", "c", "a"], [9, 2, 3, 1], [0, 20, 30, 10])
    np.testing.assert_array_equal(pos, [1, 2, 3])
    np.testing.assert_array_equal(vel, [10, 20, 30])
    for bad in (["a", "b"], ["a", "b", "c", "d"], ["a", "a", "b", "c"]):
        with pytest.raises(ValueError):
            JointOrder(["a", "b", "c"], bad)
    with pytest.raises(ValueError, match="no joint 'c'"):
        order.from_joint_state(["a", "b"], [1, 2])
    with pytest.raises(ValueError, match="2 values for 3 names"):
        order.from_joint_state(["a", "b", "c"], [1, 2])


def test_standing_state_levels_the_base_and_puts_the_feet_on_the_ground():
    """The controller node's first estimate (wbid.estimation.standing_state) against the feet of
    wbid's C++ model at the state it gives."""
    import pinocchio as pin

    from wbid.estimation import BaseEstimator, standing_state
    from wbid.robots import load_config, reference_configuration
    from wbid.sim import MujocoSim
    from wbid.walk_controller import WalkController

    config = load_config("hyq")
    wc = WalkController(config, config.urdf_text())
    q_true = reference_configuration(config, MujocoSim(config).pin_model)
    R = pin.rpy.rpyToMatrix(0.05, -0.03, 0.4)  # tilted, and a yaw the estimate cannot know
    accel = R.T @ np.array([0.0, 0.0, 9.81])  # the specific force of a robot at rest
    est = BaseEstimator(config, 1e-3)
    q, v = standing_state(est, q_true[7:], np.zeros(12), accel)
    rpy = pin.rpy.matrixToRpy(pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix())
    np.testing.assert_allclose(rpy, [0.05, -0.03, 0.0], atol=1e-12)
    wc.ctrl.update(q, v)
    z = [wc.ctrl.state.frame_position(i)[2] for i in wc.foot_ids.values()]
    assert np.mean(z) == pytest.approx(config.foot_radius, abs=1e-12)
    assert np.allclose(q[:2], 0) and np.allclose(v, 0)
    with pytest.raises(ValueError, match="gravity"):
        standing_state(est, q_true[7:], np.zeros(12), np.zeros(3))


def test_markers_show_the_solution_forces_pyramids_and_support():
    from wbid.gait import CrawlPlanner
    from wbid.robots import load_config, reference_configuration
    from wbid.ros.markers import FORCE_SCALE, PYRAMID_HEIGHT, marker_array, marker_geometry
    from wbid.sim import MujocoSim
    from wbid.walk_controller import WalkController

    config = load_config("hyq")
    wc = WalkController(config, config.urdf_text())
    q = reference_configuration(config, MujocoSim(config).pin_model)
    v = np.zeros(18)
    com, feet = wc.start(q, v)
    ref = CrawlPlanner(config.foot_frames, feet, com).reference(0.0)
    wc.control(q, v, ref)
    g = marker_geometry(wc, ref)
    forces = wc.ctrl.contact_forces()
    total = np.zeros(3)
    for f, (a, b) in g["forces"].items():
        np.testing.assert_allclose(a, feet[f], atol=1e-12)
        np.testing.assert_allclose((b - a) / FORCE_SCALE, forces[f][:3], atol=1e-9)
        total += (b - a) / FORCE_SCALE
        apex_edges = g["pyramids"][f][:4]
        for p0, p1 in apex_edges:  # slope mu, height PYRAMID_HEIGHT
            d = p1 - p0
            assert d[2] == pytest.approx(PYRAMID_HEIGHT)
            assert np.hypot(d[0], d[1]) == pytest.approx(math.sqrt(2) * wc.mu * PYRAMID_HEIGHT)
    assert total[2] == pytest.approx(wc.mass * 9.81, rel=0.02)  # standing: the feet carry the weight
    assert len(g["support"]) == 5 and np.allclose(g["support"][0], g["support"][-1])
    np.testing.assert_allclose(g["com"], com, atol=1e-3)
    from builtin_interfaces.msg import Time

    msg = marker_array(wc, ref, None, Time())
    kinds = {(m.ns, m.id) for m in msg.markers}
    assert {("forces", 0), ("friction", 3), ("support", 0), ("com", 0), ("com_ref", 0), ("active", 0)} <= kinds


# ------------------------------------------------------------------ over DDS (localhost)


@pytest.fixture
def ros(tmp_path):
    """A private DDS domain, a test node in it, and the node processes started (stopped at the end)."""
    import rclpy

    from wbid.ros.launch import ros_env, start_node, stop

    domain = 100 + (os.getpid() % 100)
    env = ros_env(domain)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("wbid_test", context=ctx)
    procs = []

    class Ros:
        path = tmp_path

        def start(self, name, *args):
            log = open(tmp_path / f"{name}.log", "w")
            p = start_node(name, ["--summary", str(tmp_path / f"{name}.json"), *args], env, log)
            procs.append(p)
            return p

        def summary(self, name):
            return json.loads((tmp_path / f"{name}.json").read_text())

        def log(self, name):
            return (tmp_path / f"{name}.log").read_text()

    r = Ros()
    r.node, r.stop = node, stop
    yield r
    for p in procs:
        if p.poll() is None:
            stop(p)
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def _wait_exit(proc, timeout, what):
    try:
        return proc.wait(timeout)
    except Exception:
        pytest.fail(f"{what} did not finish within {timeout} s")


def _run_walk_example(*args) -> tuple[dict, dict]:
    """examples/ros_walk.py with ``args``: the (sim, controller) summaries it prints."""
    import subprocess
    import sys

    from script_output import ROOT

    run = subprocess.run([sys.executable, str(ROOT / "examples/ros_walk.py"), *args], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = {k: json.loads(v) for k, v in (line.split(": ", 1) for line in run.stdout.splitlines()
                                             if line.startswith(("sim: ", "controller: ")))}
    return lines["sim"], lines["controller"]


def test_hyq_stands_then_crawls_0p3_m_on_a_twist_over_dds():
    """The whole loop over DDS (examples/ros_walk.py): wbid's estimator from the simulated IMU and
    encoders (noisy), the effort controller's joint order reversed on both sides, a Twist from
    t = 5 s until the simulator has the base 0.225 m ahead (the cycle under way completes: 2 × 0.15 m)."""
    from wbid.robots import load_config
    from wbid.sim import MujocoSim

    config = load_config("hyq")
    names = ",".join(reversed(MujocoSim(config).joint_map.joint_names))
    s, c = _run_walk_example("--quick", "--joint-names", names)
    checks = config.checks
    assert not s["fell"], s["fall_reason"]
    assert s["sim_time"] == pytest.approx(5 + 2 * 5.3 + 1) and s["damping_steps"] == 0 and s["refused_commands"] == 0
    assert c["cycles"] == 2 and c["planned_distance"] == pytest.approx(0.3)
    assert c["clipped_commands"] > 0 and c["qp_failures"] <= checks.max_qp_failures
    assert c["samples"] == s["steps"]  # every sample of the lock-step run, once
    # the CLI walk's bounds, measured in the simulator
    assert s["displacement_x"] >= checks.min_distance_fraction * 0.3, s
    assert s["displacement_x"] <= 0.33 and abs(s["displacement_y"]) < 0.02, s
    assert s["contact_slip_max"] <= checks.max_foot_slip, s
    assert s["tau_saturated_fraction"] <= checks.max_saturated_fraction, s
    assert 0.9 * 0.597 < s["base_height_min"] and s["base_height_max"] < 1.1 * 0.597, s


def test_go2_trots_2_m_on_a_twist_over_dds():
    """A dynamic gait on the Twist: Go2's commanded trot (wbid.gait.commanded_trot) under the MPC,
    1 m/s from t = 1 s until the simulator has it 1.5 m ahead (then it brakes at 1 m/s² and trots in
    place), wbid's estimator from the noisy sensors (its dynamic-gait tuning)."""
    from wbid.robots import load_config
    from wbid.walk_results import _trot_checks

    s, c = _run_walk_example("--robot", "go2", "--gait", "trot", "--distance", "2", "--stand", "1")
    checks = _trot_checks(load_config("go2"))
    assert not s["fell"], s["fall_reason"]
    assert s["damping_steps"] == 0 and c["qp_failures"] == 0 and c["mpc_failures"] == 0
    assert c["gait"] == "trot" and c["mpc_solves"] >= 0.9 * s["sim_time"] / 0.01
    assert 1.9 <= s["displacement_x"] <= 2.2 and abs(s["displacement_y"]) < 0.1, s
    assert c["planned_distance"] == pytest.approx(s["displacement_x"], abs=0.1)
    assert s["contact_slip_max"] <= checks.max_foot_slip, s


def test_sim_refuses_bad_commands_and_damps_without_fresh_ones(ros):
    """Perfect sensors: the effort a JointState reports is the torque applied over the step
    before it, so in damping mode it is −d q̇ of the sample before (d = 0.05 × limit)."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from wbid.ros.inbox import Inbox
    from wbid.ros.messages import QOS
    from wbid.sim import MujocoSim

    sim_model = MujocoSim("hyq")
    limit = sim_model.model.actuator_ctrlrange[sim_model.joint_map.ctrl_index, 1]
    sim = ros.start("sim", "--robot", "hyq", "--no-noise", "--duration", "0.2", "--command-timeout", "0.01")
    pub = ros.node.create_publisher(Float64MultiArray, "joint_efforts", QOS)
    inbox = Inbox(ros.node, {"joints": (JointState, "joint_states", QOS)})
    deadline = time.monotonic() + 60
    while inbox.latest["joints"] is None and time.monotonic() < deadline:  # the held robot's samples
        inbox.poll(0.1)
    pub.publish(Float64MultiArray(data=[0.0] * 11))  # wrong size: refused, the robot still held
    time.sleep(0.3)  # (the sim keeps the newest command only)
    pub.publish(Float64MultiArray(data=[float("nan")] * 12))  # refused
    time.sleep(0.3)
    pub.publish(Float64MultiArray(data=[0.0] * 12))  # the one command: zero torque for one step
    samples = []
    while sim.poll() is None and time.monotonic() < deadline:
        if inbox.poll(0.1):
            m = inbox.latest["joints"]
            samples.append((m.header.stamp.nanosec, np.array(m.velocity), np.array(m.effort)))
    assert _wait_exit(sim, 10, "the sim") == 0, ros.log("sim")
    s = ros.summary("sim")
    assert s["commands"] == 1 and s["refused_commands"] == 2
    assert s["damping_steps"] == s["steps"] - 1 == 199
    checked = 0
    for (t0, v0, _), (t1, _, e1) in zip(samples, samples[1:]):
        if t1 - t0 == 1_000_000 and t0 >= 2_000_000:  # consecutive steps, both in damping
            np.testing.assert_allclose(e1, np.clip(-0.05 * limit * v0, -limit, limit), atol=1e-9)
            checked += 1
    assert checked >= 10, f"only {checked} consecutive damping samples received"


def test_controller_sends_zero_efforts_and_says_why_when_data_go_stale(ros):
    """The sim stops after 1 s (a dead driver): within the bound the controller publishes zero
    efforts and an ERROR diagnostic naming stale data; SIGINT then ends it cleanly."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from std_msgs.msg import Float64MultiArray

    from wbid.ros.inbox import Inbox
    from wbid.ros.messages import QOS

    inbox = Inbox(ros.node, {"efforts": (Float64MultiArray, "joint_efforts", QOS),
                             "diag": (DiagnosticArray, "diagnostics", 10)})
    ctrl = ros.start("controller", "--robot", "hyq", "--stale-timeout", "0.05")
    deadline = time.monotonic() + 120
    while ros.node.count_publishers("/joint_efforts") == 0 and time.monotonic() < deadline:
        inbox.poll(0.1)  # (discovery: the test must see the controller's first commands)
    sim = ros.start("sim", "--robot", "hyq", "--duration", "1.0")
    efforts, errors = [], []
    while time.monotonic() < deadline and not (sim.poll() is not None and errors and efforts and not any(efforts[-1])):
        got = inbox.poll(0.05)
        if "efforts" in got:
            efforts.append(list(inbox.latest["efforts"].data))
        if "diag" in got:
            st = inbox.latest["diag"].status[0]
            if st.level == DiagnosticStatus.ERROR:
                errors.append(st.message)
    assert _wait_exit(sim, 10, "the sim") == 0
    assert any(np.any(e) for e in efforts), "the controller never commanded the robot"
    assert errors and "stale sensor data" in errors[-1], errors
    assert not any(efforts[-1])
    assert ros.stop(ctrl) == 0
    c = ros.summary("controller")
    assert c["stale_events"] >= 1 and c["controls"] >= 990


def test_controller_on_an_external_odometry_stands(ros):
    """``--estimator odometry``: the base from the sim's ``odom`` (its ground truth), contacts
    still estimated; HyQ stands 2 s, its base within 1 mm of where it started. The command topic
    remapped on both sides (``--ros-args -r``), as onto a ros2_control effort controller's."""
    remap = ["--ros-args", "-r", "joint_efforts:=/effort_controller/commands"]
    ctrl = ros.start("controller", "--robot", "hyq", "--estimator", "odometry", *remap)
    sim = ros.start("sim", "--robot", "hyq", "--odometry", "--duration", "2", *remap)
    assert _wait_exit(sim, 120, "the sim") == 0, ros.log("sim")
    assert ros.stop(ctrl) == 0
    s, c = ros.summary("sim"), ros.summary("controller")
    assert c["estimator"] == "odometry" and c["controls"] >= 1990 and c["qp_failures"] == 0
    assert not s["fell"] and s["damping_steps"] == 0
    assert math.hypot(s["displacement_x"], s["displacement_y"]) < 1e-3, s


@pytest.mark.parametrize("args, message", [
    (["controller", "--robot", "talos"], "four or more point feet"),
    (["controller", "--robot", "anymal_c_missing.toml"], "--robot"),
    (["controller", "--robot", "hyq", "--joint-names", "a,b"], "joint_names must name"),
    (["sim", "--robot", "hyq", "--joint-names", "lf_haa_joint"], "joint_names must name"),
])
def test_nodes_refuse_what_they_cannot_run_in_one_line(args, message):
    import subprocess
    import sys

    from wbid.ros.launch import ros_env

    run = subprocess.run([sys.executable, "-m", "wbid", "ros", *args], env=ros_env(199), capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 2, run.stdout + run.stderr
    assert message in run.stderr and "Traceback" not in run.stderr, run.stderr
