"""A walk in MuJoCo with the wbid controller: a quadruped's static walk (crawl) or a biped's.

:func:`run_walk` runs the simulator loop at the simulator's rate (1 kHz): state from the sim →
planner (:class:`wbid.gait.CrawlPlanner`, or :class:`wbid.gait.BipedPlanner` for two soles:
:mod:`wbid.walk_planning`) → controller (:class:`WalkController`, in
:mod:`wbid.walk_controller`) → ``sim.step(tau)``; the controller's side of it (planner, push
recovery or MPC, touchdowns, controller) is :class:`wbid.locomotion.Locomotion`, which the ROS 2
controller node ticks too. When the QP fails (``sol.ok`` False) the failure
is counted and the torques of the previous tick are sent again (zeros if the very first solve
fails). All metrics of the summary are measured on the *simulator* (MuJoCo's robot CoM, foot
sites, contact forces and base pose), not on the controller's output (:mod:`wbid.walk_results`).
The robot starts settled on the ground (:func:`settled_configuration`, :mod:`wbid.stand`, which
also has :func:`run_stand`, the standing balance).
"""

from __future__ import annotations

import math
import pathlib
import time
from typing import Any, Callable, Optional, Sequence

import numpy as np

from .robots import ControllerGains, RobotConfig, load_config, reference_configuration
from .stand import _make_sim, fall_reason, run_stand, settled_configuration
from .walk_controller import GRAVITY, WalkController, joint_damping
from .walk_log import WalkLog, log_every, walk_log_shapes
from .locomotion import Locomotion
from .walk_loop import CommandPath, plant_row, progress_bar, tick_row
from .walk_metrics import DcmError, VelocityError, WalkMetrics
from .walk_planning import crawl_params, is_biped, make_planner
from .walk_results import StandResult, WalkResult, _config_checks, _trot_checks, _walk_summary, format_summary

__all__ = [
    "WalkController",
    "WalkResult",
    "StandResult",
    "crawl_params",
    "run_walk",
    "run_stand",
    "format_summary",
    "joint_damping",
    "settled_configuration",
]


# The per-tick values WalkMetrics.update takes (all from the plant, but the controller's forces).
_METRIC_INPUTS = ("t", "com", "com_ref", "base_pos", "base_rpy", "feet", "foot_omega", "swing_refs", "stance", "load", "contact", "forces", "ctrl_forces", "tau", "qp_ok",
                  "step_time")


def _check_arguments(distance, steps, plot, video, control_rate, latency, estimator, sensors, max_time):
    """Bad arguments fail here, not after minutes of simulation. Returns the estimator
    ("ekf" when only ``sensors`` is given)."""
    from .validation import check_output_path

    if distance is not None and not math.isfinite(distance):
        raise ValueError(f"distance must be finite, got {distance!r}")
    if steps is not None and (int(steps) != steps or steps < 0):
        raise ValueError(f"steps must be an integer >= 0, got {steps!r}")
    if plot is not None:
        check_output_path(plot, None, "plot")
    if video is not None:
        check_output_path(video, None, "video")
    if control_rate is not None and not (math.isfinite(control_rate) and control_rate > 0):
        raise ValueError(f"control_rate must be a positive number of Hz, got {control_rate!r}")
    if not (math.isfinite(latency) and latency >= 0):
        raise ValueError(f"latency must be >= 0 s, got {latency!r}")
    if sensors is not None and estimator is None:
        estimator = "ekf"
    if estimator not in (None, "ekf"):
        raise ValueError(f"estimator must be None (true state) or 'ekf', got {estimator!r}")
    if max_time is not None and not (math.isfinite(max_time) and max_time >= 0):
        raise ValueError(f"max_time must be >= 0 s, got {max_time!r}")
    return estimator


def _walk_end(planner, max_time: Optional[float]) -> float:
    """The plan's duration (it grows when a push recovery re-plans), capped at ``max_time``."""
    return planner.duration if max_time is None else min(planner.duration, float(max_time))


def run_walk(
    config_name: RobotConfig | str = "hyq",
    distance: Optional[float] = 1.0,
    steps: Optional[int] = None,
    formulation: str = "reduced",
    solver: Optional[str] = None,
    com_level: str = "acceleration",
    plot: Optional[str | pathlib.Path] = None,
    video: Optional[str | pathlib.Path] = None,
    video_options: Optional[dict] = None,
    progress: bool = True,
    step_length: Optional[float] = None,
    step_height: Optional[float] = None,
    swing_duration: Optional[float] = None,
    gait_overrides: Optional[dict] = None,
    gains: Optional[ControllerGains] = None,
    force_regularization: float = 0.5,
    friction_margin: float = 1.0,
    priorities: bool = False,
    early_touchdown: bool = True,
    settled_start: bool = True,
    stop_on_fall: bool = True,
    sim=None,
    callback: Optional[Callable[[int, "WalkController", Any], None]] = None,
    controller_factory: Optional[Callable[..., "WalkController"]] = None,
    disturbances: Sequence[Any] = (),
    control_rate: Optional[float] = None,
    latency: float = 0.0,
    estimator: Optional[str] = None,
    sensors=None,
    seed: int = 0,
    max_time: Optional[float] = None,
    max_log_rows: int = 50_000,
    push_recovery: bool = True,
    gait: Optional[str] = None,
) -> WalkResult:
    """Simulate a walk of ``distance`` metres (or ``steps`` foot steps; a crawl rounds them up
    to whole gait cycles) straight ahead (or turning, ``gait_overrides={"yaw_rate": ...}``) on
    flat ground and return the logs and summary. A robot with two soles walks as a biped
    (:class:`wbid.gait.BipedPlanner`: ZMP preview control, touchdowns at their planned times, a
    recovery step in double support: :mod:`wbid.gait.biped_push_recovery`), one with point feet
    crawls (:class:`wbid.gait.CrawlPlanner`).

    The loop runs at the simulator's rate (1 kHz by default): q, v from the sim → planner
    reference → :class:`WalkController` → ``sim.step(tau)``. A failed QP is counted in
    ``summary["qp_failures"]`` and the previous torques are sent. The run stops early
    (``stop_on_fall``) when the robot falls: base height outside [0.5, 1.5] × nominal, or a
    non-foot body touching the ground.

    ``plot``: PNG path for :func:`wbid.plots.plot_walk`; ``video``: MP4 path (GIF fallback),
    ``video_options``: keyword arguments of :class:`wbid.sim.video.VideoRecorder` (fps, width,
    height, camera distance/azimuth/elevation).
    ``settled_start``: spawn with the feet pressed into the ground by their static
    penetration (see :func:`settled_configuration`) instead of just touching it.
    ``force_regularization``, ``friction_margin``: the controller's weights
    (:class:`WalkController`). ``priorities``: strict priorities between its tasks instead of
    weights (CoM ≻ swing foot ≻ trunk ≻ posture, docs/hierarchy.md).
    ``gait_overrides``: extra :class:`~wbid.gait.CrawlParams` (or
    :class:`~wbid.gait.BipedParams`) fields (e.g. com_margin, double_support_duration).
    ``gains``: the controller's (default ``config.walk_gains``).
    ``controller_factory(config, urdf_text, **controller_kw)`` makes the controller (default
    :class:`WalkController`; e.g. one with compliant contacts, see :mod:`wbid.soft`).
    ``callback(tick, walk_controller, solution)`` is called after every control step (after
    ``sim.step``).
    ``disturbances``: plant-side perturbations (pushes, payloads, floor friction, ...; see
    :mod:`wbid.sim.disturbances`), objects with ``setup(sim)`` (once, after the settled start)
    and ``apply(sim, t, ref)`` (every tick, before ``sim.step``; ``ref`` the planner's
    reference, e.g. to push during a given swing).
    ``control_rate`` (Hz): the controller runs every ``round(1 / (control_rate · dt))`` ticks
    and its torques are held in between (default: every tick). ``latency`` (s): the torques
    computed at tick k reach the robot at tick ``k + round(latency / dt)`` (the first command
    is sent until then).
    ``estimator``: None (the controller reads the simulator's true state) or "ekf": it reads the
    estimate of :class:`wbid.estimation.EstimatedState` (IMU + leg kinematics, simulated sensors
    ``sensors`` — a :class:`wbid.sim.sensors.SensorParams`, default its data-sheet noise — with
    noise seed ``seed``), and early touchdowns come from the estimated contacts, not MuJoCo's.
    Giving ``sensors`` alone implies "ekf"; the summary then also has estimate_error_xy (m,
    the estimated base position against the simulator's at the end) and estimate_drift_fraction
    (that over the distance walked). ``max_time`` (s): stop the walk there (not a fall).
    ``push_recovery``: detect a push from the controller's CoM state (capture point) and step /
    re-plan (:mod:`wbid.gait.push_recovery`, a biped's :mod:`wbid.gait.biped_push_recovery`;
    summary ``push_reactions``, ``push_steps``, ``push_step_shift_max``, ``push_reaction_times``,
    ``push_xi_error_max``).
    ``gait``: "trot", "pace" or "bound" for a quadruped's dynamic gait (:class:`wbid.gait.TrotPlanner`
    under the convex MPC of :mod:`wbid.trot_mpc`, whose forces the controller tracks; its
    parameters — speed, yaw_rate, period, ... — in ``gait_overrides``, defaults the config's
    ``[trot]``; the gains ``config.trot_gains``; judged on ``config.trot_checks``); the summary
    then adds velocity_err_{rms,max,fraction,instant_rms} (:class:`wbid.walk_metrics.VelocityError`),
    late_touchdowns, mpc_solves, mpc_failures, mpc_time_{median,p99}_us and
    mpc_qp_{median,p99}_us. None: the robot's walk (crawl or biped).
    ``max_log_rows``: the logs keep every tick up to this many ticks, else every k-th tick (the
    summary is measured at every tick whatever k: :mod:`wbid.walk_metrics`), so a 10 m walk's
    logs stay ≈ 40 MB.

    Summary (all from the simulator unless said otherwise):
        distance (base x displacement, m), planned_distance, duration (s), mean_speed;
        distance_fraction: base displacement along the planned one / the planned one (None
        when the plan does not move);
        com_err_{xy,3d}_{max,rms}: |MuJoCo CoM − planner reference|; a biped's
        dcm_err_xy_{max,rms}: the same of the divergent component of motion c + ċ / ω;
        swing_err_max: |swing foot site − swing task reference| over the swings;
        tau_ratio_max: max |τ sent| / effort limit; tau_saturated_fraction: fraction of the
        ticks with some |τ| >= ``checks.torque_saturation`` × its limit;
        foot_slip_max / foot_slip (per foot): largest horizontal displacement of a foot site
        from where its stance contact began, while planned in stance and in MuJoCo contact
        (includes the rolling of a spherical foot); contact_slip_max: the same with the rolling
        removed (the actual sliding of the touching point);
        stance_contact_lost_ticks: ticks where a fully loaded planned-stance foot had no
        contact; friction_used_max / sim_friction_used_max: largest |f_t|/f_n of the loaded feet
        (f_n >= 5 % of the weight), the controller's / MuJoCo's forces; torque_jump_max: largest
        tick-to-tick change of a sent torque (N m); early_touchdowns; qp_failures (ticks whose
        hard QP failed), qp_relaxed / qp_damping (of which the relaxed problem / the damping
        mode gave the command), stale_ticks_max (longest run without a fresh command);
        step_time_{median,p99}_us (``sol.timings.total`` of the solved ticks; wall time, so it
        depends on the machine's load);
        base_height_{min,max}; base_{z,roll,pitch}_ptp (peak-to-peak after the first second);
        fell, fall_reason; ticks; wall_time (s); with push recovery: push_reactions,
        push_steps, push_step_shift_max, push_reaction_times, push_xi_error_max.

    ``result.failed_checks`` / ``result.ok`` judge the summary against ``config.checks``
    (:mod:`wbid.checks`). Raises ValueError for a non-finite ``distance``, negative ``steps``,
    and FileNotFoundError / PermissionError when ``plot`` or ``video`` cannot be written, before
    simulating.
    """
    estimator = _check_arguments(distance, steps, plot, video, control_rate, latency, estimator, sensors,
                                 max_time)
    config = load_config(config_name) if isinstance(config_name, str) else config_name
    sim = _make_sim(config, sim)
    gains = gains if gains is not None else (config.walk_gains if gait is None else config.trot_gains)
    ckw = dict(formulation=formulation, solver=solver, com_level=com_level, gains=gains,
               force_regularization=force_regularization, friction_margin=friction_margin)
    if priorities:  # (only then: a controller_factory need not know the keyword)
        ckw["priorities"] = True
    q0 = settled_configuration(sim, config, controller_factory=controller_factory, **ckw) if settled_start else reference_configuration(config, sim.pin_model)
    sim.reset(q0)
    dt = sim.timestep
    path = CommandPath(dt, control_rate, latency)

    wc = (controller_factory or WalkController)(config, sim.urdf_text, **ckw)
    feet_names = wc.feet
    nfeet = len(feet_names)
    q, v = sim.state()
    com0, feet0 = wc.start(q, v, q_posture=q0)
    for d in disturbances:
        d.setup(sim)
    source = None  # the state the controller reads: the simulator's, or the estimator's
    if estimator == "ekf":
        from .estimation import EstimatedState, planned_stance

        from .estimation import EstimatorParams
        from .sim.sensors import SensorParams

        tuning = None if gait is None else EstimatorParams.for_dynamic_gait(sensors or SensorParams())
        source = EstimatedState(sim, sensors, tuning, seed=int(seed))
        source.reset()

    overrides = dict(step_length=step_length, step_height=step_height, swing_duration=swing_duration)
    overrides.update(gait_overrides or {})
    planner = make_planner(config, feet0, com0, distance=distance, steps=steps, gait=gait, **overrides)
    params = planner.params
    loco = Locomotion(config, wc, planner, push_recovery=push_recovery, early_touchdown=early_touchdown)
    mpc = loco.mpc  # a dynamic gait's convex MPC: its forces for the controller's force tasks

    n_ticks = int(round(_walk_end(planner, max_time) / dt))  # as planned now
    nominal_height = sim.base_height()

    recorder = None
    if video is not None:
        from .sim.video import VideoRecorder

        recorder = VideoRecorder(sim, video, **(video_options or {}))

    bar = progress_bar(progress, n_ticks, config.name)
    shapes = walk_log_shapes(nfeet, wc.robot.na)
    log = WalkLog(n_ticks, shapes, log_every(n_ticks, max_log_rows))
    checks = _config_checks(config) if mpc is None else _trot_checks(config)
    metrics = WalkMetrics(nfeet, wc.robot.effort_limit, float(config.foot_radius), dt,
                          wc.mass * GRAVITY, checks.torque_saturation, n_ticks)
    dcm = DcmError(planner.omega) if is_biped(config) and mpc is None else None
    velocity = VelocityError(planner.gait.period, dt, math.hypot(params.speed, params.lateral_speed)) if mpc else None
    fell = False
    why = ""  # the fall's reason
    wall0 = time.perf_counter()
    try:
        tick = -1
        while True:  # to the plan's end: a push recovery may lengthen the plan
            tick += 1
            if tick >= int(round(_walk_end(planner, max_time) / dt)):
                break
            t = tick * dt
            tp = t  # plan time
            q, v = sim.state() if source is None else source.state()
            # the last step's contacts and feet (the touchdown detector's 1 ms-old view)
            touching = ({f: c[0] for f, c in sim.foot_contacts().items()} if source is None
                        else source.contacts)
            # a touchdown is reported where the sim has the foot, or where the controller believes it is
            foot_at = (lambda f: sim.foot_positions()[f]) if source is None else None
            ref, offset = loco.reference(tp, touching, foot_at, due=path.due(tick))
            if path.due(tick):
                command, sol = wc.control(q, v, ref, offset)
            tau = path.send(command)
            q_true = q if source is None else sim.state()[0]  # metrics: the plant's truth
            cref = ref.com_pos if offset is None else ref.com_pos + offset[0]
            row = tick_row(wc, ref, q_true, cref, tau, sol)

            for d in disturbances:
                d.apply(sim, tp, ref)
            sim.step(tau)
            row.update(plant_row(sim, wc.feet))  # the plant at the state the controller used
            metrics.update(**{k: row[k] for k in _METRIC_INPUTS})
            if dcm is not None:
                dv = ref.com_vel if offset is None else ref.com_vel + offset[1]
                dcm.update(row["com"], sim.com_velocity(), cref, dv)
            if velocity is not None:
                velocity.update(sim.com_velocity(), ref.com_vel)
            if log.due(tick):
                log.record(**row, base_height=row["base_pos"][2], com_vel=np.array(wc.ctrl.state.com_velocity),
                           solve_time=float(sol.timings.solve))
            if source is not None:
                source.update(planned_stance(wc))
            if recorder is not None:
                recorder.step()
            if callback is not None:
                callback(tick, wc, sol)
            if bar is not None and tick % 100 == 99:
                bar.update(100)

            reason = fall_reason(sim, nominal_height, t)
            if reason:
                fell, why = True, reason
            if fell and stop_on_fall:
                break
    finally:
        if bar is not None:
            bar.update(max(0, bar.total - bar.n) if not fell else 0)
            bar.close()
        video_path = recorder.close() if recorder is not None else None
    wall = time.perf_counter() - wall0

    logs = log.arrays()
    logs["support"] = loco.support
    logs["support_t"] = np.asarray(loco.support_t)
    logs["touchdowns"] = loco.touchdowns
    summary = _walk_summary(metrics, logs, wc, planner, fell, why, wall, feet_names)
    if source is not None:  # what the controller believed at the end, against the truth
        q_est, q_true = source.state()[0], sim.state()[0]
        err = float(np.linalg.norm(q_est[:2] - q_true[:2]))
        summary["estimate_error_xy"] = err
        summary["estimate_drift_fraction"] = err / max(abs(summary["distance"]), 1e-9)
    summary.update(loco.summary())
    if dcm is not None:
        summary.update(dcm.summary())
    if velocity is not None:
        summary.update(velocity.summary())
    result = WalkResult(
        robot=config.name, formulation=str(formulation), solver=wc.settings.solver, com_level=com_level,
        params=params, feet_names=feet_names, effort_limit=np.array(wc.robot.effort_limit),
        logs=logs, summary=summary, video_path=video_path, checks=checks, gait=gait,
    )
    if plot is not None:
        from .plots import plot_walk

        plot_walk(result, plot)
    return result
