"""``wbid ros sim``: the MuJoCo robot as a ROS 2 node, publishing what a robot driver publishes.

Each step it publishes the simulation clock (``/clock``), ``joint_states`` (measured positions,
velocities and joint torques of :class:`wbid.sim.sensors.Sensors`, with their noise) and ``imu``
(gyro, specific force), stamped with the simulation time; then it applies the efforts of the
latest ``joint_efforts`` command (``std_msgs/Float64MultiArray``, in ``joint_names`` order) for
one step. ``ground_truth/odom`` (``nav_msgs/Odometry``, the base's true pose and twist, at
``ground_truth_rate``) is for observers and tests; ``odom`` at every step only with
``--odometry`` (an external estimator, e.g. motion capture, for a controller that uses one).

Stepping: ``sync`` (default) — lock-step: after publishing it waits for the command computed from
that state (at most ``command_timeout`` s of wall time; every step when the controller runs at the
simulation rate, every k-th at ``control_rate``), so the loop is deterministic whatever the load;
``realtime`` — steps at the wall clock and applies the newest command, as hardware does.
Safety: the robot is held still (not stepped) until the first command arrives; after that, a step
without a fresh command (sync: none within the timeout; realtime: the last older than
``command_timeout``) applies the damping mode ``τ = −d q̇`` (``d = damping × effort limit``), and
a malformed command (wrong size, non-finite) is refused, counted and never reaches the robot.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import WINDOW, median_p99, require_rclpy

__all__ = ["SimNodeParams", "SimNode", "main"]


@dataclass
class SimNodeParams:
    """The sim node's parameters (CLI flags of ``wbid ros sim``)."""

    robot: str = "hyq"
    mode: str = "sync"  # or "realtime"
    control_rate: float = 1000.0  # Hz: the steps a sync simulation waits for a command at
    command_timeout: Optional[float] = None  # s wall (default: sync 1.0, realtime 0.02)
    damping: float = 0.05  # damping-mode gain per N m of effort limit (s/rad)
    duration: Optional[float] = None  # s of simulation, then exit (None: until shut down)
    start_timeout: float = 120.0  # s wall to wait for the first command, then exit
    odometry: bool = False  # publish the true base state on "odom" every step
    ground_truth_rate: float = 50.0  # Hz
    noise: bool = True  # the sensors' data-sheet noise (False: perfect sensors)
    seed: int = 0
    joint_names: Optional[tuple] = None  # the command's and JointState's order (default: wbid's)
    summary: Optional[str] = None  # JSON path written at exit

    def resolved_timeout(self) -> float:
        if self.command_timeout is not None:
            return float(self.command_timeout)
        return 1.0 if self.mode == "sync" else 0.02


class _Record:
    """What the sim measures of the run (its summary) with the walk's own metrics
    (:class:`wbid.walk_metrics.WalkMetrics`, the simulator's side: a foot is in stance while MuJoCo
    has it in contact; no reference, so no tracking errors), the fall detector, and the
    controller's round trips."""

    _KEYS = ("foot_slip_max", "contact_slip_max", "tau_ratio_max", "tau_saturated_fraction", "torque_jump_max",
             "sim_friction_used_max", "base_height_min", "base_height_max", "base_z_ptp", "base_roll_ptp",
             "base_pitch_ptp")

    def __init__(self, sim, limit: np.ndarray, nominal_height: float):
        from ..walk_metrics import WalkMetrics

        self.sim, self.nominal = sim, nominal_height
        self.q0 = sim.state()[0]
        n = len(sim.foot_frames)
        self.metrics = WalkMetrics(n, limit, float(sim.config.foot_radius), sim.timestep,
                                   sim.total_mass * 9.81, sim.config.checks.torque_saturation, 1)
        self._none = np.full((n, 3), np.nan)
        self._ones = np.ones(n)
        # (the last WINDOW of each: a node may run for hours)
        self.round_trips = deque(maxlen=WINDOW)  # sync: a sample published → its command received (s)
        self.hops = deque(maxlen=WINDOW)  # a command published → received (s)
        self.fell, self.fall_reason = False, ""

    def update(self, tau: np.ndarray, t: float) -> None:
        """After a step with the torques ``tau``."""
        from ..sim.conversions import base_rpy
        from ..stand import fall_reason
        from ..walk_loop import plant_row

        sim = self.sim
        q = sim.state()[0]
        row = plant_row(sim, sim.foot_frames)
        on = row["contact"]
        self.metrics.update(t, row["com"], row["com"], q[:3], base_rpy(q), row["feet"], row["foot_omega"], self._none,
                            on, self._ones, on, row["forces"], np.zeros_like(self._none), tau, False, 0.0)
        if not self.fell:
            why = fall_reason(sim, self.nominal, t)
            self.fell, self.fall_reason = bool(why), why

    def summary(self) -> dict:
        q = self.sim.state()[0]
        m = self.metrics.summary() if self.metrics.n else {}
        out = dict(displacement_x=float(q[0] - self.q0[0]), displacement_y=float(q[1] - self.q0[1]),
                   fell=self.fell, fall_reason=self.fall_reason)
        out.update({k: m[k] for k in self._KEYS if k in m})
        out.update(median_p99("round_trip", self.round_trips, 1e6))
        out.update(median_p99("command_hop", self.hops, 1e6))
        return out


class SimNode:
    """The simulated robot behind DDS (see the module docstring). :meth:`run` steps it until
    ``duration``, a shutdown (SIGINT / SIGTERM) or ``start_timeout``; returns the summary."""

    def __init__(self, params: SimNodeParams):
        rclpy = require_rclpy()
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        from ..robots import load_config
        from ..sim import MujocoSim
        from ..sim.sensors import SensorParams, Sensors
        from ..stand import settled_configuration
        from .inbox import Inbox
        from .joint_order import JointOrder
        from .messages import QOS

        if params.mode not in ("sync", "realtime"):
            raise ValueError(f"mode must be 'sync' or 'realtime', got {params.mode!r}")
        if not (params.control_rate > 0 and params.resolved_timeout() > 0 and params.damping >= 0):
            raise ValueError("control_rate and command_timeout must be > 0, damping >= 0")
        self.params = p = params
        self.config = load_config(p.robot)
        self.sim = MujocoSim(self.config)
        q0 = settled_configuration(self.sim, self.config)
        self.sim.reset(q0)
        self.dt = self.sim.timestep
        self.dt_ns = int(round(self.dt * 1e9))
        self.order = JointOrder(self.sim.joint_map.joint_names, p.joint_names)
        self.sensors = Sensors(self.sim, SensorParams() if p.noise else SensorParams.perfect(), seed=p.seed)
        self.limit = np.array(self.sim.model.actuator_ctrlrange[self.sim.joint_map.ctrl_index, 1])
        self.d = p.damping * self.limit
        self.period = max(1, int(round(1.0 / (p.control_rate * self.dt))))
        self.truth_every = max(1, int(round(1.0 / (p.ground_truth_rate * self.dt))))
        self.frame = self.sim.model.body(self.sim.base_body).name

        self.node = rclpy.create_node("wbid_sim")
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu, JointState

        n = self.node
        self.pub_clock = n.create_publisher(Clock, "/clock", QOS)
        self.pub_joints = n.create_publisher(JointState, "joint_states", QOS)
        self.pub_imu = n.create_publisher(Imu, "imu", QOS)
        self.pub_truth = n.create_publisher(Odometry, "ground_truth/odom", QOS)
        self.pub_odom = n.create_publisher(Odometry, "odom", QOS) if p.odometry else None
        self.inbox = Inbox(n, {"efforts": (Float64MultiArray, "joint_efforts", QOS)})
        self._Clock = Clock
        self.command: Optional[np.ndarray] = None
        self.command_wall = -math.inf
        self.commands = 0
        self.refused = 0
        self.damping_steps = 0
        self.steps = 0
        self.record = _Record(self.sim, self.limit, self.sim.base_height())
        self.wall0: Optional[float] = None  # the first command's wall time

    def order_size(self) -> int:
        return len(self.order.model_names)

    # ------------------------------------------------------------------ DDS
    def _on_command(self, msg) -> None:
        from .messages import command_vector

        try:
            tau = self.order.to_model(command_vector(msg, self.order_size()))
        except ValueError as e:
            self.refused += 1
            if self.refused == 1 or self.refused % 1000 == 0:
                self.node.get_logger().warning(f"command refused ({self.refused} so far): {e}")
            return
        self.command = tau
        self.command_wall = time.perf_counter()
        self.commands += 1
        self.record.hops.append(1e-9 * (self.inbox.received["efforts"] - self.inbox.published["efforts"]))

    def _publish(self, reading, tick: int) -> None:
        """The sample of ``tick``: the controller's inputs first (the joint states last: a
        controller acts once it has them), then the clock and the ground truth, sent while the
        controller computes."""
        from .messages import imu, joint_state, odometry, stamp

        t = stamp(tick * self.dt_ns)
        self.pub_imu.publish(imu(reading.gyro, reading.accel, t, self.frame))
        truth = tick % self.truth_every == 0
        if self.pub_odom is not None or truth:
            q, v = self.sim.state()
            odom = odometry(q, v, t, "world", self.frame)
            if self.pub_odom is not None:
                self.pub_odom.publish(odom)
        o = self.order
        self.pub_joints.publish(joint_state(o.ros_names, o.to_ros(reading.q_joints), o.to_ros(reading.dq_joints),
                                            o.to_ros(reading.tau), t))
        self.pub_clock.publish(self._Clock(clock=t))
        if truth:
            self.pub_truth.publish(odom)

    def _held_reading(self):
        """The sensors of the robot held still before the first command: its IMU reads gravity
        (MuJoCo's state before a step is a limp robot's free fall)."""
        import pinocchio as pin

        reading = self.sensors.read()
        q = self.sim.state()[0]
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        reading.accel = R.T @ np.array([0.0, 0.0, 9.81])
        reading.gyro = np.zeros(3)
        return reading

    def _receive(self, timeout: float) -> None:
        if self.inbox.poll(timeout):
            self._on_command(self.inbox.latest["efforts"])

    def _wait_command(self, n_before: int, timeout: float) -> bool:
        """Wait until a command newer than the ``n_before``-th arrives (or ``timeout`` s)."""
        end = time.perf_counter() + timeout
        while self.commands == n_before:
            left = end - time.perf_counter()
            if left <= 0:
                return False
            self._receive(min(left, 0.05))
        return True

    # ------------------------------------------------------------------ the loop
    def run(self) -> dict:
        p = self.params
        log = self.node.get_logger()
        timeout = p.resolved_timeout()
        reading = self._held_reading()
        tick = 0
        started = time.perf_counter()
        # held still until the controller's first command (re-published: it may have joined late)
        while self.command is None:
            self._publish(reading, 0)
            self._wait_command(0, 0.1)
            if time.perf_counter() - started > p.start_timeout:
                log.error(f"no command within {p.start_timeout} s: exiting")
                return self.summary()
        log.info(f"first command received: {p.mode} stepping at {1 / self.dt:.0f} Hz")
        wall0 = self.wall0 = time.perf_counter()
        end_tick = math.inf if p.duration is None else int(round(p.duration / self.dt))
        sent, answered = 0, self.commands - 1  # tick 0: the command that started the run
        while tick < end_tick:
            tau = self._command(tick, sent, answered, timeout)
            self.sim.step(tau)
            tick += 1
            self.steps = tick
            reading = self.sensors.read()
            if tick < end_tick:
                if self._waits(tick):
                    # a command that came before this state cannot answer it (e.g. a safe command
                    # sent while the last step was slow): taken now, the answer awaited is the next
                    self._receive(0.0)
                sent, answered = time.time_ns(), self.commands
                self._publish(reading, tick)
            self.record.update(tau, tick * self.dt)  # (while the controller computes)
            if p.mode == "realtime":
                ahead = wall0 + tick * self.dt - time.perf_counter()
                if ahead > 0:
                    time.sleep(ahead)
        return self.summary()

    def _waits(self, tick: int) -> bool:
        """Whether a sync step waits for a command at ``tick`` (the controller's rate)."""
        return self.params.mode == "sync" and tick % self.period == 0

    def _command(self, tick: int, sent: float, answered: int, timeout: float) -> np.ndarray:
        """The torques of the step from ``tick``: the command answering its state (sync; after
        the ``answered``-th, its state published at ``sent``, system ns), the newest fresh one (realtime), or the
        damping mode's."""
        if tick == 0:
            fresh = True
        elif self._waits(tick):
            fresh = self._wait_command(answered, timeout)
            if fresh:  # the sample's publication → its command's arrival in the middleware
                self.record.round_trips.append(1e-9 * (self.inbox.received["efforts"] - sent))
        elif self.params.mode == "sync":  # between the controller's ticks: its last command holds
            fresh = True
        else:
            self._receive(0.0)
            fresh = time.perf_counter() - self.command_wall < timeout
        if fresh:
            tau = self.command
        else:
            tau = -self.d * self.sim.state()[1][6:]
            self.damping_steps += 1
            if self.damping_steps == 1 or self.damping_steps % 1000 == 0:
                self.node.get_logger().warning(f"no fresh command at t = {tick * self.dt:.3f} s: damping mode "
                                               f"({self.damping_steps} steps so far)")
        return np.clip(tau, -self.limit, self.limit)

    def summary(self) -> dict:
        wall = time.perf_counter() - self.wall0 if self.wall0 is not None else 0.0
        out = dict(robot=self.config.name, mode=self.params.mode, steps=self.steps, sim_time=self.steps * self.dt,
                   wall_time=wall, rate_hz=self.steps / wall if wall > 0 else 0.0, commands=self.commands,
                   refused_commands=self.refused, damping_steps=self.damping_steps)
        out.update(self.record.summary())
        return out

    def close(self) -> None:
        self.node.destroy_node()


def main(params: SimNodeParams, ros_args=()) -> int:
    """Run the sim node until it ends or is shut down; write the summary (``params.summary``).
    ``ros_args``: ROS 2's arguments (``--ros-args -r joint_efforts:=/effort_controller/commands ...``)."""
    from . import run_node

    return run_node(lambda: SimNode(params), SimNode.run, params.summary, ros_args)
