"""Arms in MuJoCo (a fixed base): joint-space and task-space inverse dynamics under torque limits.

The lecture's two first controllers, on the whole-body controller: ``space="joint"`` tracks a
joint trajectory with a :class:`wbid.PostureTask` (joint-space inverse dynamics, computed torque
τ = M q̈_ref + h); ``space="task"`` moves the hand along a quintic from its start to a target
with a :class:`wbid.FrameTask` (task-space inverse dynamics), a low-weight posture task resolving
the redundancy. Torque limits and the joint position / velocity limits (over 50 ms) are hard
constraints; the URDF joint damping MuJoCo applies is compensated (D q̇). ``wbid reach --robot ur5``.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from . import checks as _checks
from .gait import quintic_profile
from .reach import Reach
from .robots import RobotConfig, load_config, reference_configuration
from .walk_controller import joint_damping
from .walk_results import ArmResult, _config_checks

__all__ = ["run_arm"]

JOINT_AMPLITUDE = 0.3  # rad: each joint's swing from the reference posture (space="joint")
JOINT_PERIOD = 2.0     # s


def _controller(config: RobotConfig, urdf_text: str, solver: Optional[str]):
    import wbid

    robot = wbid.RobotModel.from_urdf_string(urdf_text, wbid.BaseType.Fixed)
    settings = wbid.ControllerSettings()
    settings.solver = solver or wbid.default_solver()
    settings.joint_limits = wbid.JointLimitSettings(velocity=True, position=True, dt=0.05)
    return robot, wbid.Controller(robot, settings)


def run_arm(config_name: RobotConfig | str = "ur5", duration: float = 2.0, space: str = "task",
            offset=(0.25, 0.0, 0.15), hand: Optional[str] = None, solver: Optional[str] = None,
            sim=None) -> ArmResult:
    """Simulates an arm for ``duration`` s tracking, in ``space`` "task", its hand (``hand``,
    default the config's first ``hand_frames``) from its start to start + ``offset`` (m, world)
    along a quintic over the first half, or in ``space`` "joint", every joint along
    q0 + a (1 − cos 2πt / :data:`JOINT_PERIOD`), a = :data:`JOINT_AMPLITUDE` rad (less where its
    range is narrower) from the reference posture q0.

    Summary: duration, hand_track_err_rms / _max (m, the hand's distance to its reference) and
    hand_err_final (to the target), or joint_err_rms / _max (rad, the largest joint error), tau_ratio_max,
    tau_saturated_fraction, torque_jump_max, qp_failures, step_time_*; the result's checks: no
    QP failure, torque saturation (the config's ``[checks]``)."""
    import wbid

    from .sim import MujocoSim

    if space not in ("task", "joint"):
        raise ValueError(f"space must be 'task' or 'joint', got {space!r}")
    if not (math.isfinite(float(duration)) and duration > 0):
        raise ValueError(f"duration must be a finite number > 0 (s), got {duration!r}")
    config = load_config(config_name) if isinstance(config_name, str) else config_name
    if not config.fixed_base:
        raise ValueError(f"{config.name} is not an arm (base = \"fixed\"): use wbid stand / reach")
    sim = sim if sim is not None else MujocoSim(config)
    q0 = reference_configuration(config, sim.pin_model)
    sim.reset(q0)
    robot, ctrl = _controller(config, sim.urdf_text, solver)
    # Task space: a weak posture (its residual, kp × joint error, grows with the reach: weight
    # 1e-3 and kp 100 cost the hand 10 mm on the UR5), only for the redundant directions.
    posture = (wbid.PostureTask(robot, weight=1.0, kp=100.0, kd=20.0) if space == "joint"
               else wbid.PostureTask(robot, weight=1e-4, kp=10.0, kd=6.3))
    posture.set_reference_from_configuration(q0)
    ctrl.add_task(posture)
    ctrl.update(q0, np.zeros(robot.nv))
    if space == "task":
        frame = Reach(frame=hand).frame_of(config)
        if not robot.has_frame(frame):
            raise ValueError(f"hand frame {frame!r} is not a frame of {config.name}")
        fid = robot.frame_id(frame)
        task = wbid.FrameTask(robot, frame, name="hand", type=wbid.FrameTaskType.Position, kp=100.0, kd=20.0)
        ctrl.add_task(task)
        start = np.array(ctrl.state.frame_position(fid))
        d = np.asarray(offset, dtype=float)
    # Each joint's sine stays inside its range (Panda's fingers: 4 cm, at a limit: they stay).
    lo, hi = sim.pin_model.lowerPositionLimit, sim.pin_model.upperPositionLimit
    amplitude = np.minimum(JOINT_AMPLITUDE, 0.45 * np.maximum(0.0, np.minimum(q0 - lo, hi - q0)))
    damping = joint_damping(sim.urdf_text, robot.actuated_joint_names)
    limit = np.array(robot.effort_limit)
    dt, n = sim.timestep, max(1, int(round(duration / sim.timestep)))
    T = duration / 2
    logs = {k: [] for k in ("t", "tau", "err", "step_time")}
    failures, tau = 0, np.zeros(robot.na)
    for i in range(n):
        t = i * dt
        if space == "task":
            s, ds, dds = quintic_profile(min(t / T, 1.0))
            inside = t < T
            ref = start + d * s
            task.set_reference(ref, None, np.concatenate([d * ds / T * inside, np.zeros(3)]),
                               np.concatenate([d * dds / T ** 2 * inside, np.zeros(3)]))
        else:
            # q0 + a (1 − cos ωt): starts at rest, where the arm is
            w = 2 * math.pi / JOINT_PERIOD
            c, sn = math.cos(w * t), math.sin(w * t)
            ref = q0 + amplitude * (1.0 - c)
            posture.set_reference(ref, amplitude * w * sn, amplitude * w * w * c)
        q, v = sim.state()
        sol = ctrl.step(q, v)
        if sol.has_command:
            tau = np.clip(np.array(sol.tau) + damping * v, -limit, limit)
        failures += not sol.ok
        st = ctrl.state
        err = (np.linalg.norm(np.array(st.frame_position(fid)) - ref) if space == "task"
               else float(np.abs(q - ref).max()))
        for key, val in (("t", t), ("tau", tau), ("err", err), ("step_time", float(sol.timings.total))):
            logs[key].append(val)
        sim.step(tau)
    logs = {k: np.asarray(v) for k, v in logs.items()}
    logs["effort_limit"] = limit
    checks = _config_checks(config)
    err, key = logs["err"], "hand_track_err" if space == "task" else "joint_err"
    summary = {
        "duration": n * dt,
        f"{key}_rms": float(np.sqrt(np.mean(err ** 2))),
        f"{key}_max": float(err.max()),
        **_checks.torque_summary(logs["tau"], limit, checks.torque_saturation),
        "qp_failures": failures,
        "step_time_median_us": float(np.median(logs["step_time"])),
        "step_time_p99_us": float(np.percentile(logs["step_time"], 99)),
    }
    if space == "task":
        q, _ = sim.state()
        ctrl.update(q, np.zeros(robot.nv))
        summary["hand_err_final"] = float(np.linalg.norm(np.array(ctrl.state.frame_position(fid)) - (start + d)))
    return ArmResult(config.name, logs, summary, checks=checks, title=f"arm, {space} space")
