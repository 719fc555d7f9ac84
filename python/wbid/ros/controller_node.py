"""``wbid ros controller``: wbid's locomotion controller as a ROS 2 node.

In: ``joint_states`` (``sensor_msgs/JointState``: positions, velocities, measured efforts — the
estimator's contact forces; without efforts, the last command stands in), ``imu``
(``sensor_msgs/Imu``: rates and specific force), with ``estimator=odometry`` also ``odom``
(``nav_msgs/Odometry``, an external estimate of the base), and ``cmd_vel``
(``geometry_msgs/Twist``: forward speed ``linear.x``, lateral ``linear.y`` (a trot's), yaw rate
``angular.z``; zero when none came for ``cmd_vel_timeout`` s). A sample is used once its JointState, Imu (and Odometry) of the
same stamp have all arrived.

Out: ``joint_efforts`` (``std_msgs/Float64MultiArray`` in the ``joint_names`` order: what a
ros2_control ``forward_command_controller`` with effort interfaces takes), ``diagnostics``
(``diagnostic_msgs/DiagnosticArray``: QP status, step time, failures, estimator, command) and
``markers`` (:mod:`.markers`).

Per sample: wbid's estimator (:class:`wbid.estimation.BaseEstimator`, IMU + leg kinematics; its
odometry frame starts at the robot's first pose, yaw 0, feet on z = 0) → the commanded planner
(``gait``: :class:`wbid.gait.CommandedCrawl`, or :class:`wbid.gait.commanded_trot.CommandedTrot`
under the convex MPC) → :class:`wbid.locomotion.Locomotion` → efforts, at ``rate`` Hz (the
estimator at every sample). ``early_command`` (default) hides the estimator's time from the
latency: the command is computed from the sample's joints and the last estimate's base predicted
one sample ahead, published, and only then is the estimator updated with the sample (≈ 0.4 ms in
Python; the base state the command uses is one sample old, its joints fresh). Stale data (no
complete sample for ``stale_timeout`` s of wall time) → zero efforts each 10 ms and an ERROR
diagnostic saying why, until samples come back.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import WINDOW, median_p99, require_rclpy

__all__ = ["ControllerNodeParams", "ControllerNode", "main"]


@dataclass
class ControllerNodeParams:
    """The controller node's parameters (CLI flags of ``wbid ros controller``)."""

    robot: str = "hyq"
    joint_names: Optional[tuple] = None  # the effort controller's joints (default: wbid's order)
    rate: float = 1000.0  # Hz of control (at most the sensors')
    sensor_rate: float = 1000.0  # Hz of the samples (the estimator's step)
    gait: str = "crawl"  # or a dynamic gait: trot, pace, bound (under the convex MPC)
    estimator: str = "wbid"  # or "odometry": the base from "odom"
    early_command: bool = True  # command before the estimator's update (see the module docstring)
    stale_timeout: float = 0.1  # s wall
    cmd_vel_timeout: float = 0.5  # s wall (0: a Twist holds until the next)
    diagnostics_rate: float = 10.0  # Hz (of samples' time)
    markers_rate: float = 20.0  # Hz (0: none)
    solver: Optional[str] = None
    summary: Optional[str] = None  # JSON path written at exit


class _Stats:
    def __init__(self):
        # (the last WINDOW ticks: a node may run for hours)
        self.step_us = deque(maxlen=WINDOW)
        self.latency_us = deque(maxlen=WINDOW)
        self.compute_us = deque(maxlen=WINDOW)

    def summary(self) -> dict:
        return {**median_p99("step_time", self.step_us), **median_p99("latency", self.latency_us),
                **median_p99("compute", self.compute_us)}


class ControllerNode:
    """The controller behind DDS (see the module docstring); :func:`main` spins it."""

    def __init__(self, params: ControllerNodeParams):
        rclpy = require_rclpy()
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu, JointState
        from std_msgs.msg import Float64MultiArray
        from visualization_msgs.msg import MarkerArray

        from ..robots import load_config
        from ..walk_controller import WalkController
        from .inbox import Inbox
        from .joint_order import JointOrder
        from .messages import QOS

        p = self.params = params
        if p.estimator not in ("wbid", "odometry"):
            raise ValueError(f"estimator must be 'wbid' or 'odometry', got {p.estimator!r}")
        if not (p.rate > 0 and p.sensor_rate > 0 and p.stale_timeout > 0 and p.cmd_vel_timeout >= 0):
            raise ValueError("rate, sensor_rate, stale_timeout must be > 0 and cmd_vel_timeout >= 0")
        from ..walk_planning import DYNAMIC_GAITS, check_gait

        self.config = load_config(p.robot)
        check_gait(self.config, p.gait)  # before any set-up
        dynamic = p.gait in DYNAMIC_GAITS
        self.wc = WalkController(self.config, self.config.urdf_text(), solver=p.solver,
                                 gains=self.config.trot_gains if dynamic else self.config.walk_gains)
        self.order = JointOrder(self.wc.robot.actuated_joint_names, p.joint_names)
        self.dt = 1.0 / p.sensor_rate
        self.period = 1.0 / p.rate
        self.loco = None  # made at the first sample
        from ..estimation import BaseEstimator, EstimatorParams
        from ..sim.sensors import SensorParams

        # (the data-sheet sensors' tuning: the node does not know the robot's actual noise)
        tuning = (EstimatorParams.for_dynamic_gait if dynamic else EstimatorParams.from_sensors)(SensorParams())
        self.estimator = BaseEstimator(self.config, self.dt, tuning)
        self.t0_ns: Optional[int] = None
        self._last_ns = -1
        self._last_control = -math.inf
        self._watched = 0.0
        self.last_sample_wall: Optional[float] = None
        self.stale = False
        self.stale_events = 0
        self.ticks = 0
        self.controls = 0
        self.tau = np.zeros(len(self.order.model_names))
        self.ref = self.offset = self.sol = None
        self.twist = (0.0, 0.0, 0.0)
        self.twist_wall = -math.inf
        self.stats = _Stats()

        self.node = n = rclpy.create_node("wbid_controller")
        self.pub_efforts = n.create_publisher(Float64MultiArray, "joint_efforts", QOS)
        self.pub_diag = n.create_publisher(DiagnosticArray, "diagnostics", 10)
        self.pub_markers = n.create_publisher(MarkerArray, "markers", 10) if p.markers_rate > 0 else None
        if self.pub_markers is not None:
            from .markers import MarkerSet

            self.markers = MarkerSet(self.wc.feet, frame="odom")
        topics = {"joints": (JointState, "joint_states", QOS), "imu": (Imu, "imu", QOS),
                  "cmd_vel": (Twist, "cmd_vel", QOS)}
        if p.estimator == "odometry":
            topics["odom"] = (Odometry, "odom", QOS)
        self.inbox = Inbox(n, topics)

    # ------------------------------------------------------------------ inputs
    def spin(self) -> None:
        """Wait for messages and act on them, until interrupted (KeyboardInterrupt)."""
        inbox = self.inbox
        while True:
            got = inbox.poll(0.01)
            now = time.perf_counter()
            if "cmd_vel" in got:
                self._on_twist(inbox.latest["cmd_vel"])
            if got - {"cmd_vel"}:
                self._try_tick()
            if now - self._watched >= 0.01:
                self._watched = now
                self._watchdog()

    def _on_twist(self, msg) -> None:
        command = (float(msg.linear.x), float(msg.linear.y), float(msg.angular.z))
        if not all(math.isfinite(x) for x in command):
            self.node.get_logger().warning("cmd_vel with non-finite values ignored")
            return
        self.twist, self.twist_wall = command, time.perf_counter()

    def _try_tick(self) -> None:
        from .messages import nanoseconds

        js, imu, odom = (self.inbox.latest.get(k) for k in ("joints", "imu", "odom"))
        if js is None or imu is None:
            return
        ns = nanoseconds(js.header.stamp)
        if ns <= self._last_ns or ns != nanoseconds(imu.header.stamp):
            return
        if self.params.estimator == "odometry" and (odom is None or nanoseconds(odom.header.stamp) != ns):
            return
        self._last_ns = ns
        try:
            self._tick(ns, js, imu, odom)
        except ValueError as e:  # a malformed sample: the last command stands, say why
            self.node.get_logger().error(f"sample at {ns * 1e-9:.3f} s refused: {e}")

    # ------------------------------------------------------------------ the tick
    def _tick(self, ns: int, js, imu, odom) -> None:
        from .messages import efforts

        now = time.perf_counter()
        reading = self._reading(ns, js, imu)
        if self.stale:
            self.node.get_logger().info("sensor data fresh again: control resumes")
            self.stale = False
        estimated = True
        if self.loco is None:
            q, v = self._start(ns, reading, odom)
        elif self.params.early_command:
            q, v = self._predicted(reading, odom)
            estimated = False
        else:
            q, v = self._estimate(reading, odom)
        self.ticks += 1
        self.last_sample_wall = time.perf_counter()  # (after the start's set-up: not stale data)
        t = reading.t
        if t - self._last_control >= self.period - 1e-9 or not self.controls:
            self._last_control = t
            self._command_twist(now)
            ref, offset = self.loco.reference(t, self.estimator.contacts)
            tau, sol = self.loco.control(q, v, ref, offset)
            self.tau, self.ref, self.offset, self.sol = tau, ref, offset, sol
            self.pub_efforts.publish(efforts(self.order.to_ros(tau), self.order.ros_names))
            self.controls += 1
            # the sample's publication (one DDS hop), its reception (the wait here) → this command
            done, box = time.time_ns(), self.inbox
            self.stats.latency_us.append((done - box.published["joints"]) * 1e-3)
            self.stats.compute_us.append((done - box.received["joints"]) * 1e-3)
            if sol.ok:
                self.stats.step_us.append(float(sol.timings.total))
            self._periodic(js.header.stamp)
        if not estimated:  # the estimator's update, after the command is out
            self._estimate(reading, odom)

    def _reading(self, ns: int, js, imu):
        """The sample as a :class:`~wbid.sim.sensors.SensorReading` in wbid's joint order (time
        from the first sample); ValueError when it is malformed or not finite."""
        from ..sim.sensors import SensorReading

        fields = [js.position, js.velocity] + ([js.effort] if len(js.effort) else [])
        q_j, dq_j, *tau_j = self.order.from_joint_state(js.name, *fields)
        g, a = imu.angular_velocity, imu.linear_acceleration
        t = (ns - (self.t0_ns if self.t0_ns is not None else ns)) * 1e-9
        reading = SensorReading(t, np.array([g.x, g.y, g.z]), np.array([a.x, a.y, a.z]), q_j, dq_j,
                                tau_j[0] if tau_j else self.tau.copy())
        if not (np.all(np.isfinite(reading.gyro)) and np.all(np.isfinite(reading.accel))
                and np.all(np.isfinite(q_j)) and np.all(np.isfinite(dq_j)) and np.all(np.isfinite(reading.tau))):
            raise ValueError("non-finite values")
        return reading

    def _estimate(self, reading, odom):
        """The estimator's update with a sample (the base from ``odom`` when given)."""
        from ..estimation import planned_stance
        from .messages import base_state

        q, v = self.estimator.update(reading, planned_stance(self.wc))
        if odom is not None:
            q[:7], v[:6] = base_state(odom)
        self._q_est, self._v_est = q, v
        return q, v

    def _predicted(self, reading, odom):
        """The state for an early command: this sample's joints, the base of the last estimate
        one sample ahead (or this sample's odometry)."""
        import pinocchio as pin

        from .messages import base_state

        q = pin.integrate(self.estimator.model, self._q_est, self._v_est * self.dt)
        v = self._v_est.copy()
        q[7:], v[6:] = reading.q_joints, reading.dq_joints
        if odom is not None:
            q[:7], v[:6] = base_state(odom)
        return q, v

    def _start(self, ns: int, reading, odom):
        from ..locomotion import Locomotion
        from ..walk_planning import commanded_planner
        from .messages import base_state

        self.t0_ns = ns
        reading.t = 0.0
        from ..estimation import standing_state

        q, v = standing_state(self.estimator, reading.q_joints, reading.dq_joints, reading.accel)
        heading = 0.0
        if odom is not None:
            q[:7], v[:6] = base_state(odom)
            from ..sim.conversions import base_rpy

            heading = float(base_rpy(q)[2])
        self.estimator.reset(q, v)
        self._q_est, self._v_est = q.copy(), v.copy()
        com0, feet0 = self.wc.start(q, v, heading0=heading)
        planner = commanded_planner(self.config, feet0, com0, self.params.gait, heading)
        self.loco = Locomotion(self.config, self.wc, planner, push_recovery=False, record=False)
        self.node.get_logger().info(f"{self.config.name}: {self.params.gait} started at the first sample "
                                    f"(estimator {self.params.estimator})")
        return q, v

    def _command_twist(self, now: float) -> None:
        command = self.twist
        if self.params.cmd_vel_timeout > 0 and now - self.twist_wall > self.params.cmd_vel_timeout:
            command = (0.0, 0.0, 0.0)
        self.loco.planner.command(*command)

    # ------------------------------------------------------------------ outputs
    def _periodic(self, stamp) -> None:
        p = self.params
        k_diag = max(1, int(round(p.rate / p.diagnostics_rate))) if p.diagnostics_rate > 0 else 0
        if k_diag and self.controls % k_diag == 1 % k_diag:
            self.publish_diagnostics()
        if self.pub_markers is not None:
            k = max(1, int(round(p.rate / p.markers_rate)))
            if self.controls % k == 1 % k:
                from .markers import marker_geometry

                self.markers.update(marker_geometry(self.wc, self.ref, self.offset), stamp)
            else:
                self.markers.publish_next(self.pub_markers)

    def diagnostic_values(self) -> dict:
        sol, planner = self.sol, self.loco.planner if self.loco is not None else None
        return {
            "qp_status": str(sol.status).split(".")[-1] if sol is not None else "none",
            "step_time_us": f"{sol.timings.total:.1f}" if sol is not None else "nan",
            "qp_failures": str(self.wc.failures), "ticks": str(self.ticks), "estimator": self.params.estimator,
            "command": "forward {:.3f} m/s, lateral {:.3f} m/s, yaw {:.3f} rad/s".format(*self.twist),
            "cycles": str(getattr(planner, "n_cycles", 0)),
            "plan_error": getattr(planner, "last_error", None) or "", "stale_events": str(self.stale_events),
        }

    def publish_diagnostics(self, level: Optional[bytes] = None, message: str = "") -> None:
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        st = DiagnosticStatus(name="wbid_controller", hardware_id=self.config.name)
        if level is None:
            ok = self.sol is not None and self.sol.ok
            level = DiagnosticStatus.OK if ok else DiagnosticStatus.WARN
            message = "controlling" if ok else "QP failed: relaxed or damping command sent"
        st.level, st.message = level, message
        st.values = [KeyValue(key=k, value=v) for k, v in self.diagnostic_values().items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.node.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def _watchdog(self) -> None:
        """Stale data → zero efforts (the drives' torque-off) and an ERROR diagnostic, every 10 ms."""
        from diagnostic_msgs.msg import DiagnosticStatus

        if self.last_sample_wall is None or self.loco is None:  # not started: nothing to guard
            return
        age = time.perf_counter() - self.last_sample_wall
        if age <= self.params.stale_timeout:
            return
        why = f"stale sensor data: last complete sample {age * 1e3:.0f} ms ago (bound {self.params.stale_timeout * 1e3:.0f} ms)"
        if not self.stale:
            self.stale = True
            self.stale_events += 1
            self.node.get_logger().error(why + ": sending zero efforts")
        self._publish_zero()
        self.publish_diagnostics(DiagnosticStatus.ERROR, why)

    def summary(self) -> dict:
        planner = self.loco.planner if self.loco is not None else None
        out = dict(robot=self.config.name, estimator=self.params.estimator, samples=self.ticks,
                   controls=self.controls, qp_failures=self.wc.failures, stale_events=self.stale_events,
                   gait=self.params.gait, cycles=getattr(planner, "n_cycles", 0),
                   clipped_commands=planner.clipped if planner else 0,
                   planned_distance=planner.planned_distance if planner else 0.0,
                   lateral_ignored=getattr(planner, "lateral_ignored", 0))
        if self.loco is not None:
            out.update(self.loco.summary())  # a dynamic gait's MPC figures, touchdowns
        out.update(self.stats.summary())
        return out

    def _publish_zero(self) -> None:
        """Zero efforts: the safe command (stale data, shutdown)."""
        from .messages import efforts

        self.pub_efforts.publish(efforts(np.zeros(len(self.order.ros_names)), self.order.ros_names))

    def close(self) -> None:
        """A last zero command (the controller is going away), then the node."""
        try:
            if self.loco is not None:
                self._publish_zero()
        finally:
            self.node.destroy_node()


def main(params: ControllerNodeParams, ros_args=()) -> int:
    """Spin the controller node until SIGINT / SIGTERM; write the summary (``params.summary``).
    ``ros_args``: ROS 2's arguments (``--ros-args -r joint_efforts:=/effort_controller/commands ...``)."""
    from . import run_node

    return run_node(lambda: ControllerNode(params), lambda node: node.spin() or node.summary(), params.summary,
                    ros_args)
