"""Message conversions and QoS shared by the nodes (ROS conventions: REP 103/105; Pinocchio's on
wbid's side: a free-flyer's quaternion (x, y, z, w) and its twist in the base frame, as
``nav_msgs/Odometry``'s twist in ``child_frame_id``)."""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

__all__ = ["QOS", "stamp", "seconds", "nanoseconds", "joint_state", "imu", "odometry", "base_state", "efforts",
           "command_vector"]

#: Reliable, newest sample only: a late sample is useless to a controller, a lost one stalls a
#: lock-step simulation. (A best-effort subscriber, e.g. a plotter, still matches it.)
QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def stamp(nanoseconds: int) -> Time:
    """A ``builtin_interfaces/Time`` from integer nanoseconds (exact: sim time is ticks × dt)."""
    sec, nsec = divmod(int(nanoseconds), 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def seconds(t: Time) -> float:
    return t.sec + 1e-9 * t.nanosec


def nanoseconds(t: Time) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def joint_state(names, position, velocity, effort, t: Time) -> JointState:
    m = JointState()
    m.header.stamp = t
    m.name = list(names)
    m.position, m.velocity, m.effort = (np.asarray(a, dtype=float).tolist() for a in (position, velocity, effort))
    return m


def imu(gyro, accel, t: Time, frame: str) -> Imu:
    """An ``Imu`` with rates and specific force (IMU frame); no orientation (covariance[0] = -1,
    the convention for "not provided": wbid's estimator integrates the gyro itself)."""
    m = Imu()
    m.header.stamp, m.header.frame_id = t, frame
    m.orientation_covariance[0] = -1.0
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = (float(x) for x in gyro)
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = (float(x) for x in accel)
    return m


def odometry(q, v, t: Time, frame: str = "odom", child: str = "base_link") -> Odometry:
    """Base pose (world) and twist (base frame) of a Pinocchio free-flyer state (q, v)."""
    m = Odometry()
    m.header.stamp, m.header.frame_id, m.child_frame_id = t, frame, child
    p, o = m.pose.pose.position, m.pose.pose.orientation
    p.x, p.y, p.z = (float(x) for x in q[0:3])
    o.x, o.y, o.z, o.w = (float(x) for x in q[3:7])
    lin, ang = m.twist.twist.linear, m.twist.twist.angular
    lin.x, lin.y, lin.z = (float(x) for x in v[0:3])
    ang.x, ang.y, ang.z = (float(x) for x in v[3:6])
    return m


def base_state(m: Odometry) -> tuple[np.ndarray, np.ndarray]:
    """(q[:7], v[:6]) of the base from an Odometry (its twist in the base frame)."""
    p, o = m.pose.pose.position, m.pose.pose.orientation
    lin, ang = m.twist.twist.linear, m.twist.twist.angular
    q = np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w])
    n = np.linalg.norm(q[3:7])
    if not (np.all(np.isfinite(q)) and n > 0.5):
        raise ValueError("Odometry pose is not finite or its quaternion is not a rotation")
    q[3:7] /= n
    return q, np.array([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z])


def efforts(tau_ros, names) -> Float64MultiArray:
    """A ``forward_command_controller`` command: one value per joint, in its ``joints`` order
    (the layout names the dimension "joints"; the controller itself reads ``data`` only)."""
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label="joints", size=len(names), stride=len(names))]
    m.data = np.asarray(tau_ros, dtype=float).tolist()
    return m


def command_vector(m: Float64MultiArray, n: int) -> np.ndarray:
    """The efforts of a command, checked: ``n`` finite values, else ValueError."""
    tau = np.asarray(m.data, dtype=float)
    if tau.shape != (n,):
        raise ValueError(f"effort command of {tau.size} values, the robot has {n} joints")
    if not np.all(np.isfinite(tau)):
        raise ValueError("effort command with non-finite values")
    return tau
